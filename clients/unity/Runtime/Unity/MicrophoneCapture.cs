using System;
using System.Threading;
using System.Threading.Tasks;
using MRPoS.Core;
using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>
    /// Feeds the microphone (or, in the editor, a <see cref="WavReplay"/>) to the voice activity detector and
    /// raises each finished command as a 16 kHz WAV with the seconds the user actually spoke. A clip of
    /// several channels is mixed to one; no microphone yet (the permission prompt still open, a headset
    /// that lists its device late) is asked again every few seconds. The hand menu's Talk, held, cuts a
    /// command by its press and release instead of by voice activity (<see cref="HoldTalk"/>). The WAV is
    /// made off the main thread: 48 kHz to 16 kHz for a long command is more than a frame's work.
    /// </summary>
    public class MicrophoneCapture : MonoBehaviour
    {
        [Tooltip("Asked of the microphone; the clip may run at another rate, which is what is used")]
        public int requestedRate = 16000;
        public float calibrationSeconds = 2f;
        [Tooltip("Seconds between tries while no microphone is there")]
        public float retrySeconds = 2f;
        [Tooltip("Replays a WAV instead of the microphone (play mode without a headset)")]
        public WavReplay replay;

        public event Action VoiceStarted;
        /// <summary>The command's WAV, how long the user spoke (the closing silence excluded) and how it was cut.</summary>
        public event Action<byte[], double, Capture> CommandFinished;
        public event Action<string> Status;

        public VoiceActivityDetector Vad { get; private set; }
        public bool Available { get; private set; }
        AudioClip _clip;
        int _read, _rate, _channels = 1;
        float _nextTry;
        string _lastProblem;
        NoiseCalibration _calibration;
        SynchronizationContext _main;

        void Awake() { _main = SynchronizationContext.Current; }

        /// <summary>Talk pressed (pinch-and-hold on the hand menu's Talk): a command starts now and lasts until <see cref="ReleaseTalk"/>.</summary>
        public void HoldTalk()
        {
            if (!Available || _calibration != null) return;
            Raise(Vad.Hold());
        }

        public void ReleaseTalk()
        {
            if (!Available) return;
            Raise(Vad.Release());
        }

        void Raise(VadEvent e)
        {
            if (e == VadEvent.VoiceStarted && VoiceStarted != null) VoiceStarted();
            if (e != VadEvent.VoiceEnded || CommandFinished == null) return;
            var samples = Vad.TakeCommand();
            int rate = _rate;
            double voiced = Vad.LastVoicedSeconds;
            var capture = Vad.LastCapture;
            Task.Run(() => Wav.Encode(samples, rate)).ContinueWith(t => _main.Post(_ =>
            {
                if (t.IsFaulted) Say("the command could not be encoded: " + t.Exception.GetBaseException().Message);
                else if (CommandFinished != null) CommandFinished(t.Result, voiced, capture);
            }, null));
        }

        void OnEnable()
        {
            if (replay != null && !replay.Ready)
            {
                Say(replay.Problem + "; listening to the microphone instead");
                replay = null;
            }
            if (replay != null)
            {
                _rate = replay.SampleRate;
                Vad = new VoiceActivityDetector(_rate);
                Available = true;
                return;
            }
            TryStart();
        }

        void TryStart()
        {
            _nextTry = Time.unscaledTime + retrySeconds;
            if (Microphone.devices.Length == 0)
            {
                Unavailable("no microphone yet: voice commands are off until one answers (allow the microphone, check the Microphone capability)");
                return;
            }
            _clip = Microphone.Start(null, true, 10, requestedRate);
            if (_clip == null)
            {
                Unavailable("the microphone did not start; trying again");
                return;
            }
            _rate = _clip.frequency;  // what the device delivers, not what was asked for
            _channels = Mathf.Max(1, _clip.channels);
            Vad = new VoiceActivityDetector(_rate);
            _read = 0;
            Available = true;
            if (_lastProblem != null) Say("microphone on");
            _lastProblem = null;
        }

        void Unavailable(string why)
        {
            Available = false;
            if (why != _lastProblem) Say(why);  // once, not at every retry
            _lastProblem = why;
        }

        void OnDisable()
        {
            if (_clip != null) Microphone.End(null);
            _clip = null;
        }

        /// <summary>The hand menu's Calibration button: measures the next seconds of the quiet room, then sets the threshold.</summary>
        public void Calibrate()
        {
            if (!Available) return;
            _calibration = new NoiseCalibration(Vad, _rate, calibrationSeconds);
            Say("measuring the room for " + calibrationSeconds + " s: stay quiet");
        }

        void Update()
        {
            if (!Available)
            {
                if (replay == null && enabled && Time.unscaledTime >= _nextTry) TryStart();
                return;
            }
            float[] chunk = replay != null ? replay.Next(Time.deltaTime) : ReadClip();
            if (chunk == null || chunk.Length == 0) return;
            if (_calibration != null)
            {
                if (_calibration.Feed(chunk))
                {
                    Say("voice threshold " + _calibration.Threshold.ToString("0.000"));
                    _calibration = null;
                }
                return;
            }
            foreach (var e in Vad.Feed(chunk)) Raise(e);
        }

        float[] ReadClip()
        {
            int pos = Microphone.GetPosition(null);
            int count = MicRing.Unread(pos, _read, _clip.samples);
            if (count == 0) return null;
            var chunk = new float[count * _channels];  // GetData fills every channel of each frame, interleaved
            _clip.GetData(chunk, _read);  // GetData wraps around the end of a looping clip
            _read = pos;
            return Channels.ToMono(chunk, _channels);
        }

        void Say(string text)
        {
            Debug.Log("MRPoS: " + text);
            if (Status != null) Status(text);
        }
    }
}
