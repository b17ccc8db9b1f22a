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
