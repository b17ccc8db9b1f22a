using System;
using MRPoS.Core;
using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>Feeds the microphone to the voice activity detector; raises a finished command as a WAV.</summary>
    public class MicrophoneCapture : MonoBehaviour
    {
        public int sampleRate = 16000;
        public float calibrationSeconds = 2f;
        public event Action VoiceStarted;
        public event Action<byte[]> CommandFinished;

        public VoiceActivityDetector Vad { get; private set; }
        AudioClip _clip;
        int _read;

        void OnEnable()
        {
            Vad = new VoiceActivityDetector(sampleRate);
            _clip = Microphone.Start(null, true, 10, sampleRate);
            _read = 0;
        }

        void OnDisable() { Microphone.End(null); }

        /// <summary>The hand menu's Calibration button: measure the quiet room and set the threshold.</summary>
        public void Calibrate()
        {
            int n = (int)(calibrationSeconds * sampleRate);
            var noise = new float[n];
            int end = Microphone.GetPosition(null);
            _clip.GetData(noise, (end - n + _clip.samples) % _clip.samples);
            Debug.Log("MRPoS: voice threshold " + Vad.Calibrate(noise));
        }

        void Update()
        {
            int pos = Microphone.GetPosition(null);
            int count = (pos - _read + _clip.samples) % _clip.samples;
            if (count == 0) return;
            var chunk = new float[count];
            _clip.GetData(chunk, _read);
            _read = pos;
            switch (Vad.Feed(chunk))
            {
                case VadEvent.VoiceStarted: if (VoiceStarted != null) VoiceStarted(); break;
                case VadEvent.VoiceEnded:
                    if (CommandFinished != null) CommandFinished(Wav.Encode(Vad.TakeCommand(), sampleRate));
                    break;
            }
        }
    }
}
