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

        /// <summary>
        /// Band-limited resampling: each output sample is the input convolved with a Hann-windowed sinc
        /// whose cut-off is the lower rate's Nyquist frequency (times 0.95), so what a 48 kHz headset
        /// microphone hears above 8 kHz does not fold back into the speech band as it would with linear
        /// interpolation.
        /// </summary>
        public static float[] Resample(float[] samples, int from, int to)
        {
            if (from == to) return samples;
            int n = (int)((long)samples.Length * to / from);
            var outp = new float[n];
            double ratio = (double)to / from;
            double cutoff = 0.95 * Math.Min(1.0, ratio);  // of the input's Nyquist frequency
            double half = Taps / cutoff;                  // the kernel's half-width, in input samples
            for (int i = 0; i < n; i++)
            {
                double centre = i / ratio;
                int first = Math.Max(0, (int)Math.Ceiling(centre - half)), last = Math.Min(samples.Length - 1, (int)Math.Floor(centre + half));
                double sum = 0, weight = 0;
                for (int k = first; k <= last; k++)
                {
                    double t = k - centre;
                    double h = cutoff * Sinc(cutoff * t) * (0.5 + 0.5 * Math.Cos(Math.PI * t / half));
                    sum += samples[k] * h;
                    weight += h;
                }
                // normalised by the kernel's own sum: a constant stays that constant at the clip's ends too
                outp[i] = weight != 0 ? (float)(sum / weight) : 0f;
            }
            return outp;
        }

        const int Taps = 16;  // zero crossings of the sinc on each side

        static double Sinc(double x) { return x == 0 ? 1.0 : Math.Sin(Math.PI * x) / (Math.PI * x); }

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
