// WAV in the form the backend reads directly: 16 kHz, mono, 16-bit PCM.
using System;
using System.IO;
using System.Text;

namespace MRPoS.Core
{
    public static class Wav
    {
        public const int SampleRate = 16000;

        /// <summary>
        /// Encode samples in [-1, 1] at <paramref name="rate"/> Hz as 16 kHz mono PCM16: a rate that is a
        /// whole multiple of 16 kHz (48 kHz, the HoloLens 2's) is decimated with a precomputed kernel
        /// (<see cref="Decimator"/>), any other rate resampled band-limited (<see cref="Resample"/>).
        /// Seconds of audio cost milliseconds either way, but call it off the main thread all the same.
        /// </summary>
        public static byte[] Encode(float[] samples, int rate)
        {
            var pcm = rate == SampleRate ? samples
                : rate % SampleRate == 0 ? Decimator.For(rate / SampleRate).Apply(samples)
                : Resample(samples, rate, SampleRate);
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

        internal const int Taps = 16;  // zero crossings of the sinc on each side

        internal static double Sinc(double x) { return x == 0 ? 1.0 : Math.Sin(Math.PI * x) / (Math.PI * x); }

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

    /// <summary>
    /// Decimation by a whole factor (48 kHz to 16 kHz is exactly 3:1): the same Hann-windowed sinc as
    /// <see cref="Wav.Resample"/>, but computed once, since every output sample sits on an input sample
    /// and so sees the same kernel. Each output is a dot product of 2·16·factor+1 taps, with no sine or
    /// cosine per tap (the general resampler's cost: a frame stall on a headset for a long command).
    /// </summary>
    public sealed class Decimator
    {
        static readonly System.Collections.Generic.Dictionary<int, Decimator> Made = new System.Collections.Generic.Dictionary<int, Decimator>();

        public readonly int Factor;
        readonly double[] _kernel;  // centred: index Half is the output sample's own input sample
        readonly int _half;

        Decimator(int factor)
        {
            Factor = factor;
            double cutoff = 0.95 / factor;  // of the input's Nyquist frequency: the output's, less a margin
            double half = Wav.Taps / cutoff;
            _half = (int)Math.Floor(half);
            _kernel = new double[2 * _half + 1];
            for (int k = -_half; k <= _half; k++)
                _kernel[k + _half] = cutoff * Wav.Sinc(cutoff * k) * (0.5 + 0.5 * Math.Cos(Math.PI * k / half));
        }

        /// <summary>The decimator for <paramref name="factor"/>, made on first use and kept (thread-safe).</summary>
        public static Decimator For(int factor)
        {
            if (factor < 1) throw new ArgumentOutOfRangeException("factor");
            lock (Made)
            {
                Decimator d;
                if (!Made.TryGetValue(factor, out d)) Made[factor] = d = new Decimator(factor);
                return d;
            }
        }

        public int KernelLength { get { return _kernel.Length; } }

        public float[] Apply(float[] samples)
        {
            if (Factor == 1) return samples;
            int n = samples.Length / Factor;
            var outp = new float[n];
            for (int i = 0; i < n; i++)
            {
                int centre = i * Factor;
                int first = Math.Max(0, centre - _half), last = Math.Min(samples.Length - 1, centre + _half);
                double sum = 0, weight = 0;
                for (int k = first; k <= last; k++)
                {
                    double h = _kernel[k - centre + _half];
                    sum += samples[k] * h;
                    weight += h;
                }
                // normalised by the taps used: a constant stays that constant at the clip's ends too
                outp[i] = weight != 0 ? (float)(sum / weight) : 0f;
            }
            return outp;
        }
    }
}
