using System.IO;
using MRPoS.Core;
using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>
    /// Play mode without a headset: a recorded command (a WAV file) stands in for the microphone, played
    /// in real time after <see cref="delaySeconds"/>, and again each time <see cref="Replay"/> is called.
    /// </summary>
    public class WavReplay : MonoBehaviour
    {
        [Tooltip("A 16 kHz mono PCM16 WAV, e.g. one of the project's shared recordings; relative paths are under StreamingAssets")]
        public string path = "command.wav";
        public float delaySeconds = 1f;
        /// <summary>Why nothing plays (no file, not a PCM16 WAV), or null.</summary>
        public string Problem { get; private set; }

        // Loaded on first use: MicrophoneCapture.OnEnable may ask for the rate before this Awake runs.
        public int SampleRate { get { Load(); return _rate; } }
        /// <summary>Whether the file was read (loads it on first use).</summary>
        public bool Ready { get { Load(); return Problem == null; } }

        float[] _samples;
        int _rate = 16000;
        double _at;

        void Awake() { Load(); Replay(); }

        void Load()
        {
            if (_samples != null) return;
            _samples = new float[0];
            var full = Path.IsPathRooted(path) ? path : Path.Combine(Application.streamingAssetsPath, path);
            try
            {
                _samples = Wav.Decode(File.ReadAllBytes(full), out _rate);
            }
            catch (System.Exception e) when (e is IOException || e is System.UnauthorizedAccessException || e is System.FormatException)
            {
                Problem = $"WavReplay cannot play '{full}': {e.Message}";
                Debug.LogWarning(Problem);
            }
        }

        [ContextMenu("Replay")]
        public void Replay() { _at = -delaySeconds; }

        /// <summary>The samples of the next <paramref name="seconds"/> (silence before the start and after the end).</summary>
        public float[] Next(float seconds)
        {
            Load();
            int n = Mathf.Max(0, Mathf.RoundToInt(seconds * SampleRate));
            var chunk = new float[n];
            for (int i = 0; i < n; i++)
            {
                long k = (long)System.Math.Floor(_at * SampleRate) + i;
                chunk[i] = k >= 0 && k < _samples.Length ? _samples[k] : 0f;
            }
            _at += n / (double)SampleRate;
            return chunk;
        }
    }
}
