// Wire shapes of the MRPoS API (positions and rotations in the image-target frame, Unity axes).
using System.Collections.Generic;
using System.Runtime.Serialization;

namespace MRPoS.Core
{
    [DataContract]
    public class Label
    {
        [DataMember(Name = "id")] public string Id;
        [DataMember(Name = "name")] public string Name;
        [DataMember(Name = "aliases")] public List<string> Aliases = new List<string>();
        [DataMember(Name = "position")] public Vec3 Position;
        [DataMember(Name = "version")] public int Version;
    }

    [DataContract]
    public class Beacon
    {
        [DataMember(Name = "id")] public string Id;
        [DataMember(Name = "position")] public Vec3 Position;
        [DataMember(Name = "rotation")] public Quat Rotation;
        [DataMember(Name = "label_id")] public string LabelId;
        [DataMember(Name = "version")] public int Version;
        [DataMember(Name = "deleted")] public bool Deleted;
        [DataMember(Name = "created_by")] public string CreatedBy;
    }

    [DataContract]
    public class PointerSample
    {
        [DataMember(Name = "t", Order = 0)] public double T;
        [DataMember(Name = "x", Order = 1)] public double X;
        [DataMember(Name = "y", Order = 2)] public double Y;
        [DataMember(Name = "z", Order = 3)] public double Z;

        public PointerSample() { }
        public PointerSample(double t, Vec3 p) { T = t; X = p.X; Y = p.Y; Z = p.Z; }
    }

    [DataContract]
    public class InteractionRequest
    {
        [DataMember(Name = "mode", Order = 0)] public string Mode;
        [DataMember(Name = "pointer", Order = 1)] public List<PointerSample> Pointer = new List<PointerSample>();
        [DataMember(Name = "beacon_id", Order = 2, EmitDefaultValue = false)] public string BeaconId;
        [DataMember(Name = "dry_run", Order = 3)] public bool DryRun;
        /// <summary>"hold" (Talk was held: addressed to the system) or "listening" (voice activity cut it).</summary>
        [DataMember(Name = "capture", Order = 4)] public string Capture = "listening";
    }

    [DataContract]
    public class Timing
    {
        [DataMember(Name = "voice_s")] public double VoiceS;
        [DataMember(Name = "stt_s")] public double SttS;
        [DataMember(Name = "extract_s")] public double ExtractS;
        [DataMember(Name = "clustering_s")] public double ClusteringS;
        [DataMember(Name = "total_s")] public double TotalS;
    }

    [DataContract]
    public class CandidatePose
    {
        [DataMember(Name = "position")] public Vec3 Position;
        [DataMember(Name = "rotation")] public Quat Rotation;
        [DataMember(Name = "label_id")] public string LabelId;
        [DataMember(Name = "label")] public string Label;
    }

    [DataContract]
    public class Navigation
    {
        [DataMember(Name = "id")] public string Id;
        [DataMember(Name = "beacon_id")] public string BeaconId;
        [DataMember(Name = "robot_id")] public string RobotId;
        [DataMember(Name = "status")] public string Status;
        [DataMember(Name = "cancel_requested")] public bool CancelRequested;
        [DataMember(Name = "error_code")] public int? ErrorCode;
        [DataMember(Name = "error_msg")] public string ErrorMsg;
    }

    [DataContract]
    public class InteractionResult
    {
        [DataMember(Name = "mode")] public string Mode;
        [DataMember(Name = "outcome")] public string Outcome;
        [DataMember(Name = "reason")] public string Reason;
        [DataMember(Name = "transcript")] public string Transcript;
        [DataMember(Name = "labels")] public List<string> Labels = new List<string>();
        [DataMember(Name = "method")] public string Method;
        [DataMember(Name = "beacons")] public List<Beacon> Beacons = new List<Beacon>();
        [DataMember(Name = "candidates")] public List<CandidatePose> Candidates = new List<CandidatePose>();
        [DataMember(Name = "navigation")] public Navigation Navigation;
        [DataMember(Name = "timing")] public Timing Timing;
    }

    /// <summary>What a study trial cost so far (the server works it out from the log).</summary>
    [DataContract]
    public class TrialMetrics
    {
        [DataMember(Name = "duration_s")] public double DurationS;
        [DataMember(Name = "adds")] public int Adds;
        [DataMember(Name = "edits")] public int Edits;
        [DataMember(Name = "ignored")] public int Ignored;
        [DataMember(Name = "missing")] public int Missing;
    }

    /// <summary>A study trial bound to this headset's token (GET /v1/trials/current): what the Stage button shows.</summary>
    [DataContract]
    public class Trial
    {
        [DataMember(Name = "id")] public string Id;
        [DataMember(Name = "participant")] public string Participant;
        [DataMember(Name = "condition")] public string Condition;
        [DataMember(Name = "stage")] public string Stage;
        [DataMember(Name = "participant_ends")] public bool ParticipantEnds;
        [DataMember(Name = "running")] public bool Running;
        [DataMember(Name = "started_at")] public string StartedAt;
        [DataMember(Name = "metrics")] public TrialMetrics Metrics;

        /// <summary>Seconds from the trial's start to <paramref name="nowUtc"/> (the server writes UTC).</summary>
        public double SecondsSince(System.DateTime nowUtc)
        {
            var started = System.DateTime.Parse(StartedAt, System.Globalization.CultureInfo.InvariantCulture,
                System.Globalization.DateTimeStyles.AdjustToUniversal | System.Globalization.DateTimeStyles.AssumeUniversal);
            return System.Math.Max(0, (nowUtc - started).TotalSeconds);
        }

        /// <summary>The Stage button's line, as the web page words it.</summary>
        public static string Describe(Trial t, double elapsedS)
        {
            if (t == null) return "no trial running on this headset";
            var m = t.Metrics ?? new TrialMetrics();
            return t.Participant + " \u00b7 " + t.Condition + " \u00b7 " + t.Stage + " \u00b7 " +
                System.Math.Round(elapsedS, System.MidpointRounding.AwayFromZero).ToString(System.Globalization.CultureInfo.InvariantCulture) + " s \u00b7 " +
                m.Adds + " add, " + m.Edits + " edit";
        }
    }

    /// <summary>GET /v1/state: every live label and beacon, as of event <see cref="Seq"/>.</summary>
    [DataContract]
    public class Room
    {
        [DataMember(Name = "log")] public string Log;
        [DataMember(Name = "seq")] public long Seq;
        [DataMember(Name = "labels")] public List<Label> Labels = new List<Label>();
        [DataMember(Name = "beacons")] public List<Beacon> Beacons = new List<Beacon>();
    }

    /// <summary>GET /v1/events: only the log and its head are read here.</summary>
    [DataContract]
    public class EventPage
    {
        [DataMember(Name = "log")] public string Log;
        [DataMember(Name = "head")] public long Head;
    }

    [DataContract]
    public class UndoResult
    {
        [DataMember(Name = "undone")] public List<long> Undone = new List<long>();  // seqs: 64-bit on the server
    }

    [DataContract]
    public class RobotPose
    {
        [DataMember(Name = "position")] public Vec3 Position;
        [DataMember(Name = "rotation")] public Quat Rotation;
    }

    [DataContract]
    public class Robot
    {
        [DataMember(Name = "robot_id")] public string RobotId;
        [DataMember(Name = "pose")] public RobotPose Pose;  // null: not localised, no pose yet
        [DataMember(Name = "age_s")] public double? AgeS;
        [DataMember(Name = "stale")] public bool Stale;  // the pose is old: the robot may be elsewhere by now
        [DataMember(Name = "navigation")] public Navigation Navigation;
        [DataMember(Name = "condition")] public RobotCondition Condition;
    }

    /// <summary>Localised, Nav2 ready, battery, as the robot's daemon last said; a null field: not said.</summary>
    [DataContract]
    public class RobotCondition
    {
        [DataMember(Name = "localised")] public bool? Localised;
        [DataMember(Name = "navigation_ready")] public bool? NavigationReady;
        [DataMember(Name = "battery_pct")] public double? BatteryPct;
        [DataMember(Name = "charging")] public bool? Charging;
        [DataMember(Name = "docked")] public bool? Docked;

        /// <summary>Only what is wrong or worth knowing, as the web page words it (robotstatus.ts).</summary>
        public static string Describe(Robot r)
        {
            var c = r.Condition;
            var parts = new List<string>();
            bool said = c != null && c.Localised == true;
            if ((c != null && c.Localised == false) || (r.Pose == null && !said)) parts.Add("not localised: give it its initial pose");
            else if (r.Pose == null) parts.Add("no pose report yet");  // localised, its pose reports not back yet (a restart)
            if (c != null && c.NavigationReady == false) parts.Add("Nav2 not active");
            if (c != null && c.BatteryPct.HasValue)
                parts.Add("battery " + System.Math.Round(c.BatteryPct.Value, System.MidpointRounding.AwayFromZero).ToString(System.Globalization.CultureInfo.InvariantCulture) + " %" + (c.Charging == true ? ", charging" : ""));
            else if (c != null && c.Charging == true) parts.Add("charging");
            if (c != null && c.Docked == true) parts.Add("docked");
            return string.Join(" \u00b7 ", parts);
        }
    }

    /// <summary>An RFC 9457 problem document, as every error answer of the API carries.</summary>
    [DataContract]
    public class Problem
    {
        [DataMember(Name = "type")] public string Type;
        [DataMember(Name = "title")] public string Title;
        [DataMember(Name = "status")] public int Status;
        [DataMember(Name = "detail")] public string Detail;
    }

    [DataContract]
    internal class LabelCreate
    {
        [DataMember(Name = "name", Order = 0)] public string Name;
        [DataMember(Name = "aliases", Order = 1)] public List<string> Aliases;
        [DataMember(Name = "position", Order = 2)] public Vec3 Position;
    }

    /// <summary>POST /v1/beacons and PATCH /v1/beacons/{id}: a pose, and the gesture's time where placed by hand.</summary>
    [DataContract]
    public class BeaconPlace
    {
        [DataMember(Name = "position", Order = 0)] public Vec3 Position;
        [DataMember(Name = "rotation", Order = 1)] public Quat Rotation;
        [DataMember(Name = "placed_in_s", Order = 2, EmitDefaultValue = false)] public double? PlacedInS;
    }
}
