// WAV in the form the backend reads directly: 16 kHz, mono, 16-bit PCM.
using System;
using System.IO;
using System.Text;

namespace MRPoS.Core
{
    public static class Wav
    {
        public const int SampleRate = 16000;

        /// <summary>Encode samples in [-1, 1] at <paramref name="rate"/> Hz as 16 kHz mono PCM16 (linear resampling).</summary>
        public static byte[] Encode(float[] samples, int rate)
        {
            var pcm = rate == SampleRate ? samples : Resample(samples, rate, SampleRate);
            using (var s = new MemoryStream())
            using (var w = new BinaryWriter(s))
            {
                int dataBytes = pcm.Length * 2;
                w.Write(Encoding.ASCII.GetBytes("RIFF"));
                w.Write(36 + dataBytes);
                w.Write(Encoding.ASCII.GetBytes("WAVEfmt "));
                w.Write(16);
                w.Write((short)1);  // PCM
                w.Write((short)1);  // mono
                w.Write(SampleRate);
                w.Write(SampleRate * 2);
                w.Write((short)2);
                w.Write((short)16);
                w.Write(Encoding.ASCII.GetBytes("data"));
                w.Write(dataBytes);
                foreach (var x in pcm)
                    w.Write((short)Math.Round(Math.Max(-1f, Math.Min(1f, x)) * 32767));
                w.Flush();
                return s.ToArray();
            }
        }

        public static float[] Resample(float[] samples, int from, int to)
        {
            int n = (int)((long)samples.Length * to / from);
            var outp = new float[n];
            for (int i = 0; i < n; i++)
            {
                double src = (double)i * from / to;
                int j = (int)src;
                double f = src - j;
                float a = samples[Math.Min(j, samples.Length - 1)], b = samples[Math.Min(j + 1, samples.Length - 1)];
                outp[i] = (float)(a + (b - a) * f);
            }
            return outp;
        }

        /// <summary>Read a PCM16 WAV (mono, or the first channel of several). Returns samples and rate.</summary>
        public static float[] Decode(byte[] data, out int rate)
        {
            using (var r = new BinaryReader(new MemoryStream(data)))
            {
                if (Encoding.ASCII.GetString(r.ReadBytes(4)) != "RIFF") throw new FormatException("not a RIFF file");
                r.ReadInt32();
                if (Encoding.ASCII.GetString(r.ReadBytes(4)) != "WAVE") throw new FormatException("not a WAVE file");
                int channels = 1, bits = 16;
                rate = 0;
                while (r.BaseStream.Position < r.BaseStream.Length)
                {
                    string id = Encoding.ASCII.GetString(r.ReadBytes(4));
                    int size = r.ReadInt32();
                    if (id == "fmt ")
                    {
                        r.ReadInt16();
                        channels = r.ReadInt16();
                        rate = r.ReadInt32();
                        r.ReadInt32();
                        r.ReadInt16();
                        bits = r.ReadInt16();
                        r.ReadBytes(size - 16);
                    }
                    else if (id == "data")
                    {
                        if (bits != 16) throw new FormatException("only 16-bit PCM is read here");
                        int frames = size / (2 * channels);
                        var samples = new float[frames];
                        for (int i = 0; i < frames; i++)
                        {
                            samples[i] = r.ReadInt16() / 32768f;
                            for (int c = 1; c < channels; c++) r.ReadInt16();
                        }
                        return samples;
                    }
                    else r.ReadBytes(size);
                }
                throw new FormatException("no data chunk");
            }
        }
    }
}
