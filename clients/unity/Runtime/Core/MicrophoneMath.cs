// The arithmetic of a looping microphone clip and of Calibration, kept out of the MonoBehaviour so
// that it is tested here.
using System.Collections.Generic;

namespace MRPoS.Core
{
    public static class MicRing
    {
        /// <summary>
        /// Samples recorded since <paramref name="lastRead"/> in a looping clip of <paramref name="clipSamples"/>
        /// samples whose write position is now <paramref name="position"/> (it wraps to 0 at the end).
        /// </summary>
        public static int Unread(int position, int lastRead, int clipSamples)
        {
            if (clipSamples <= 0) return 0;
            return ((position - lastRead) % clipSamples + clipSamples) % clipSamples;
        }
    }

    public static class Channels
    {
        /// <summary>
        /// One channel from a clip's interleaved samples: the mean of its channels (a headset's array
        /// microphone may deliver two or more; taking only the first would drop half of what was said
        /// toward the other).
        /// </summary>
        public static float[] ToMono(float[] interleaved, int channels)
        {
            if (channels <= 1) return interleaved;
            var mono = new float[interleaved.Length / channels];
            for (int i = 0; i < mono.Length; i++)
            {
                float sum = 0;
                for (int c = 0; c < channels; c++) sum += interleaved[i * channels + c];
                mono[i] = sum / channels;
            }
            return mono;
        }
    }

    /// <summary>
    /// The Calibration button: measures the room from now on (not the seconds before the press, which
    /// hold the user's own voice pressing it) and then sets the VAD's threshold.
    /// </summary>
    public sealed class NoiseCalibration
    {
        readonly VoiceActivityDetector _vad;
        readonly int _needed;
        readonly List<float> _noise = new List<float>();

        public NoiseCalibration(VoiceActivityDetector vad, int sampleRate, double seconds = 2.0)
        {
            _vad = vad;
            _needed = (int)(sampleRate * seconds);
        }

        public bool Done { get; private set; }
        public double Threshold { get; private set; }

        /// <summary>Feed the audio that follows the press; true once enough was heard and the threshold is set.</summary>
        public bool Feed(float[] samples)
        {
            if (Done) return true;
            int take = System.Math.Min(samples.Length, _needed - _noise.Count);
            for (int i = 0; i < take; i++) _noise.Add(samples[i]);
            if (_noise.Count < _needed) return false;
            Threshold = _vad.Calibrate(_noise.ToArray());
            Done = true;
            return true;
        }
    }
}
