// Voice activity: energy above a threshold starts a command, a stretch of silence ends it, and no
// command outlasts MaxCommandSeconds (steady noise must not keep the microphone open for ever).
// Talk held (the hand menu's Talk, pinched and held) starts a command at once and only its release
// ends it: the server hears that the sentence was addressed to it (capture "hold").
using System;
using System.Collections.Generic;

namespace MRPoS.Core
{
    public enum VadEvent { None, VoiceStarted, VoiceEnded }

    /// <summary>How a command's audio was cut: by voice activity alone, or by a held Talk.</summary>
    public enum Capture { Listening, Hold }

    public static class Captures
    {
        /// <summary>The request's <c>capture</c> field.</summary>
        public static string Wire(Capture c) { return c == Capture.Hold ? "hold" : "listening"; }
    }

    public sealed class VoiceActivityDetector
    {
        public double FrameSeconds = 0.02;
        /// <summary>RMS above which a frame counts as voice (the paper's minimum volume threshold).</summary>
        public double Threshold = 0.02;
        /// <summary>Hysteresis: while speaking, a frame is silent only below Threshold * ReleaseRatio.</summary>
        public double ReleaseRatio = 0.6;
        public double OnsetSeconds = 0.06;
        public double SilenceSeconds = 0.6;
        /// <summary>Audio kept from before the onset, so the first syllable is not clipped.</summary>
        public double PreRollSeconds = 0.3;
        public double MaxCommandSeconds = 8.0;
        /// <summary>A held Talk is the person's to end, but not a microphone left open by a hand that froze.</summary>
        public double MaxHeldSeconds = 20.0;

        readonly int _rate;
        readonly List<float> _pending = new List<float>();
        readonly List<float> _command = new List<float>();
        readonly Queue<float[]> _preRoll = new Queue<float[]>();
        int _loudFrames, _quietFrames, _commandFrames;
        bool _held;

        public bool Speaking { get; private set; }
        /// <summary>The last command ran into MaxCommandSeconds instead of ending in silence.</summary>
        public bool LastWasCut { get; private set; }
        /// <summary>Seconds from the onset to the end of the voice (the closing silence excluded) of the last command.</summary>
        public double LastVoicedSeconds { get; private set; }
        /// <summary>How the last command was cut.</summary>
        public Capture LastCapture { get; private set; }
        /// <summary>Talk is held now.</summary>
        public bool Held { get { return _held; } }

        public VoiceActivityDetector(int sampleRate) { _rate = sampleRate; }

        /// <summary>Set the threshold from the room's noise: the Calibration button's job.</summary>
        public double Calibrate(float[] roomNoise, double factor = 3.0, double minimum = 0.005)
        {
            Threshold = Math.Max(minimum, Rms(roomNoise, 0, roomNoise.Length) * factor);
            return Threshold;
        }

        public static double Rms(float[] x, int start, int count)
        {
            double sum = 0;
            for (int i = start; i < start + count; i++) sum += x[i] * x[i];
            return count == 0 ? 0 : Math.Sqrt(sum / count);
        }

        /// <summary>Feed microphone samples; returns every voice event they complete, in order.</summary>
        public List<VadEvent> Feed(float[] samples)
        {
            var events = new List<VadEvent>();
            _pending.AddRange(samples);
            int frame = (int)(_rate * FrameSeconds);
            while (_pending.Count >= frame)
            {
                var f = _pending.GetRange(0, frame).ToArray();
                _pending.RemoveRange(0, frame);
                var e = Step(f);
                if (e != VadEvent.None) events.Add(e);
            }
            return events;
        }

        /// <summary>
        /// Talk pressed: a command starts now (with the pre-roll, so a word begun just before the press is
        /// kept), or the one voice activity already started becomes a held one.
        /// </summary>
        public VadEvent Hold()
        {
            _held = true;
            if (Speaking) return VadEvent.None;
            Begin();
            return VadEvent.VoiceStarted;
        }

        /// <summary>Talk released: the held command ends here, whatever the room's loudness.</summary>
        public VadEvent Release()
        {
            if (!_held) return VadEvent.None;
            _held = false;
            if (!Speaking) return VadEvent.None;  // it already ran into MaxHeldSeconds
            _command.AddRange(_pending);  // the part of a frame heard before the release
            _pending.Clear();
            return End(Capture.Hold, false, false);
        }

        void Begin()
        {
            Speaking = true;
            _quietFrames = 0;
            _commandFrames = 0;
            _command.Clear();
            foreach (var f in _preRoll) _command.AddRange(f);
            _preRoll.Clear();
        }

        VadEvent End(Capture capture, bool silent, bool cut)
        {
            Speaking = false;
            _loudFrames = 0;
            LastCapture = capture;
            LastWasCut = cut && !silent;
            LastVoicedSeconds = (_commandFrames - (silent || capture == Capture.Hold ? _quietFrames : 0)) * FrameSeconds;
            return VadEvent.VoiceEnded;
        }

        VadEvent Step(float[] frame)
        {
            double rms = Rms(frame, 0, frame.Length);
            if (!Speaking)
            {
                _preRoll.Enqueue(frame);
                while (_preRoll.Count * FrameSeconds > PreRollSeconds + OnsetSeconds) _preRoll.Dequeue();
                _loudFrames = rms > Threshold ? _loudFrames + 1 : 0;
                if (_loudFrames * FrameSeconds >= OnsetSeconds)
                {
                    Begin();
                    return VadEvent.VoiceStarted;
                }
                return VadEvent.None;
            }
            _command.AddRange(frame);
            _commandFrames++;
            _quietFrames = rms < Threshold * ReleaseRatio ? _quietFrames + 1 : 0;
            if (_held)
                return _commandFrames * FrameSeconds >= MaxHeldSeconds ? End(Capture.Hold, false, true) : VadEvent.None;
            bool silent = _quietFrames * FrameSeconds >= SilenceSeconds;
            bool cut = _commandFrames * FrameSeconds >= MaxCommandSeconds;
            if (silent || cut) return End(Capture.Listening, silent, cut);
            return VadEvent.None;
        }

        /// <summary>The last command's audio (pre-roll, speech and the closing silence).</summary>
        public float[] TakeCommand()
        {
            var a = _command.ToArray();
            _command.Clear();
            return a;
        }
    }
}
