// A study session as the headset takes part in it: the trial's condition decides whether spoken
// commands are on, the manual condition places beacons by air tap (MRNaB's baseline, the paper's
// comparison), and what the experimenter sends this device (instructions, the voice calibration)
// is shown on its panel. Sheets are answered on a phone or the experimenter's page, not here.
using System;
using System.Collections.Generic;
using System.Runtime.Serialization;

namespace MRPoS.Core
{
    [DataContract]
    public class Prompt
    {
        [DataMember(Name = "seq")] public long Seq;
        [DataMember(Name = "step")] public string Step;
        [DataMember(Name = "condition")] public string Condition;
        [DataMember(Name = "stage")] public string Stage;
        [DataMember(Name = "done")] public bool Done;
    }

    /// <summary>GET /v1/prompts/current: what this device is to show now.</summary>
    [DataContract]
    public class ShownPrompt
    {
        [DataMember(Name = "prompt")] public Prompt Prompt;
        [DataMember(Name = "study_name")] public string StudyName;
        [DataMember(Name = "instruction")] public string Instruction;
        [DataMember(Name = "calibration")] public List<string> Calibration = new List<string>();
    }

    [DataContract]
    public class Transcription
    {
        [DataMember(Name = "text")] public string Text;
    }

    public static class StudyCondition
    {
        /// <summary>
        /// Whether this headset listens for spoken commands: not in a running trial of the manual condition,
        /// where the server refuses them too (409 spoken-commands-off) and the participant places by hand.
        /// </summary>
        public static bool SpokenCommandsOn(Trial running)
        {
            return running == null || !running.Running || running.Condition != "manual";
        }

        public const string ManualHint = "manual trial: spoken commands are off. Air-tap the floor where the robot should stand, " +
            "drag toward where it should face and let go; air-tap a beacon first to move it";
    }

    public enum Gesture { None, Pressed, Taken, AwaitingHeading, Placed }

    /// <summary>A beacon placed by hand: where it stands, where it faces, and the gesture's seconds (the study's generation time).</summary>
    public sealed class HandPlaced
    {
        public Vec3 Position;
        public Quat Rotation;
        public string BeaconId;  // null: a new beacon; else the one taken, moved here (an Edit)
        public double Seconds;
    }

    /// <summary>
    /// MRNaB's air-tap placement, as the web page's manual condition does it (hand.ts): pinch on the floor
    /// where the robot should stand, drag the ray toward where it should face, let go. A release too close
    /// to the spot sets no heading (a hand shakes): the next tap sets it. A tap on a beacon takes it, and
    /// the next placement moves it. Fed once a frame with the pinch, the floor hit and the beacon under the ray.
    /// </summary>
    public sealed class HandPlacement
    {
        /// <summary>Shorter drags than this set no heading.</summary>
        public const double MinAimM = 0.15;

        Vec3? _at;
        double _pressedAt;
        bool _down;

        public Vec3? Pending { get { return _at; } }
        public string Taken { get; private set; }
        /// <summary>The placement of the last <see cref="Gesture.Placed"/>.</summary>
        public HandPlaced Last { get; private set; }

        public Gesture Tick(double now, bool pinched, Vec3? floor, string beaconUnderRay)
        {
            bool pressed = pinched && !_down, released = !pinched && _down;
            _down = pinched;
            if (pressed)
            {
                if (_at.HasValue) return floor.HasValue && Aim(floor.Value, now) ? Gesture.Placed : Gesture.AwaitingHeading;
                if (beaconUnderRay != null)
                {
                    Taken = beaconUnderRay;
                    return Gesture.Taken;
                }
                if (!floor.HasValue) return Gesture.None;
                _at = new Vec3(floor.Value.X, 0, floor.Value.Z);
                _pressedAt = now;
                return Gesture.Pressed;
            }
            if (released && _at.HasValue)
                return floor.HasValue && Aim(floor.Value, now) ? Gesture.Placed : Gesture.AwaitingHeading;
            return Gesture.None;
        }

        /// <summary>The beacon the gesture in progress would make, facing <paramref name="to"/>; null without a heading yet.</summary>
        public HandPlaced Preview(Vec3 to)
        {
            if (!_at.HasValue || Distance(_at.Value, to) < MinAimM) return null;
            return new HandPlaced { Position = _at.Value, Rotation = Facing(_at.Value, to), BeaconId = Taken };
        }

        public void Cancel()
        {
            _at = null;
            Taken = null;
        }

        bool Aim(Vec3 to, double now)
        {
            var placed = Preview(to);
            if (placed == null) return false;
            placed.Seconds = Math.Round((now - _pressedAt) * 1000) / 1000;
            Last = placed;
            Cancel();
            return true;
        }

        static double Distance(Vec3 a, Vec3 b) { return Math.Sqrt((a.X - b.X) * (a.X - b.X) + (a.Z - b.Z) * (a.Z - b.Z)); }

        /// <summary>Unity yaw toward <paramref name="to"/> across the floor (the server's rule for a beacon's facing).</summary>
        public static Quat Facing(Vec3 from, Vec3 to)
        {
            return Quat.FromUnityYaw(Math.Atan2(to.X - from.X, to.Z - from.Z) * 180.0 / Math.PI);
        }
    }

    /// <summary>
    /// The voice calibration the experimenter sends (the paper's preparation): each prompt read aloud once,
    /// what the recogniser heard shown, then the next; done when every prompt was said.
    /// </summary>
    public sealed class CalibrationRound
    {
        readonly List<string> _prompts;

        public CalibrationRound(List<string> prompts) { _prompts = prompts ?? new List<string>(); }

        public int Index { get; private set; }
        public string LastHeard { get; private set; }
        public bool Finished { get { return Index >= _prompts.Count; } }
        public string Current { get { return Finished ? null : _prompts[Index]; } }

        /// <summary>What was heard for the current prompt; nothing heard keeps the prompt to say again.</summary>
        public void Heard(string text)
        {
            LastHeard = (text ?? "").Trim();
            if (LastHeard.Length > 0 && !Finished) Index++;
        }

        public string Describe()
        {
            var heard = LastHeard == null ? "" : LastHeard.Length == 0 ? "nothing was heard: say it again, a little louder\n" : "heard \u201c" + LastHeard + "\u201d\n";
            if (Finished) return heard + "voice calibration done: thank you";
            return heard + "say: \u201c" + Current + "\u201d (" + (Index + 1) + " of " + _prompts.Count + ")";
        }
    }

    public static class PromptPanel
    {
        /// <summary>The headset's panel for a step the experimenter sent; null: nothing to show.</summary>
        public static string Describe(ShownPrompt shown)
        {
            if (shown == null || shown.Prompt == null || shown.Prompt.Done) return null;
            var p = shown.Prompt;
            switch (p.Step)
            {
                case "instructions":
                    return "your next trial" + (p.Stage != null ? ", " + p.Stage : "") + ": " + p.Condition + "\n" +
                        (shown.Instruction ?? "") + "\npress Stage when you have read this";
                case "calibration":
                    return "voice calibration: say each sentence as it is shown";
                default:
                    return "the questionnaire (" + p.Step + ") is on your phone or the experimenter's laptop";
            }
        }
    }
}
