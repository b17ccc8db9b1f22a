// Whether the image target's frame can be trusted: commands are sent in it, so none before it is.
namespace MRPoS.Core
{
    /// <summary>What the tracker says of the image target (Vuforia's TargetStatus, in our words).</summary>
    public enum TargetTracking { NotSeen, Tracked, ExtendedTracked, Limited, Lost, NoTracker }

    /// <summary>
    /// A build without an image tracker (Vuforia not in the project) has only the head's start frame.
    /// That is the frame in the editor's play mode, where there is no marker at all; on a device it puts
    /// every beacon wherever the app happened to start, so it is refused there unless the set-up says its
    /// marker is fixed to that frame (a lab rig that starts the app at the marker, on purpose).
    /// </summary>
    public static class TrackerlessPolicy
    {
        public static TargetTracking Status(bool inEditor, bool fixedMarkerOnDevice)
        {
            return inEditor || fixedMarkerOnDevice ? TargetTracking.Tracked : TargetTracking.NoTracker;
        }
    }

    /// <summary>
    /// Listening and the preview wait for the image target: before its first detection the target
    /// frame is the head's start frame, and a beacon placed then lands somewhere else. Tracked and
    /// extended-tracked (the target out of view, the device's own tracking holding it) are good;
    /// limited or lost are not. Scale is checked twice: the anchor's frame must be unscaled (API
    /// positions are local positions under it), and the width the tracker takes the marker to be
    /// must be its printed width (when that is configured) — either one off puts every beacon off
    /// by the same factor.
    /// </summary>
    public sealed class TrackingGate
    {
        readonly double _printedWidthM;
        readonly double _tolerance;

        public TrackingGate(double printedWidthM = 0, double tolerance = 0.05)
        {
            _printedWidthM = printedWidthM;
            _tolerance = tolerance;
        }

        public TargetTracking Status { get; private set; }
        public double FrameScale { get; private set; } = 1;
        public double TargetWidthM { get; private set; }
        public bool EverTracked { get; private set; }

        /// <param name="frameScale">the anchor's world scale (1: metres are metres)</param>
        /// <param name="targetWidthM">the width the tracker takes the marker to be; 0: unknown</param>
        public void Update(TargetTracking status, double frameScale = 1, double targetWidthM = 0)
        {
            Status = status;
            FrameScale = frameScale;
            TargetWidthM = targetWidthM;
            if (status == TargetTracking.Tracked) EverTracked = true;
        }

        bool Off(double ratio) { return System.Math.Abs(ratio - 1) > _tolerance; }

        bool FrameScaled { get { return Off(FrameScale); } }

        bool WidthOff { get { return _printedWidthM > 0 && TargetWidthM > 0 && Off(TargetWidthM / _printedWidthM); } }

        /// <summary>Whether a command may be listened for and sent now.</summary>
        public bool Ready
        {
            get
            {
                return EverTracked && !FrameScaled && !WidthOff
                    && (Status == TargetTracking.Tracked || Status == TargetTracking.ExtendedTracked);
            }
        }

        /// <summary>What to tell the user while not <see cref="Ready"/>; null when ready.</summary>
        public string Reason
        {
            get
            {
                if (Ready) return null;
                if (FrameScaled)
                    return "the image target's frame is scaled " + FrameScale.ToString("0.###") + "x: beacons would be off by as much; "
                        + "put ImageTargetAnchor on a child of the image target whose world scale is 1";
                if (WidthOff)
                    return "Vuforia takes the marker to be " + (TargetWidthM * 100).ToString("0.0") + " cm wide, but it is printed "
                        + (_printedWidthM * 100).ToString("0.0") + " cm wide: set the Image Target's width to the printed size";
                if (Status == TargetTracking.NoTracker)
                    return "this build has no image tracker (Vuforia is not in the project): beacons would be placed in the frame the app "
                        + "started in, not at the marker. Add Vuforia (README: Vuforia), or tick ImageTargetAnchor's "
                        + "'Fixed Marker On Device' for a rig whose app always starts at the marker";
                if (!EverTracked) return "look at the printed marker: commands are placed relative to it, and it has not been seen yet";
                return "the marker's position is uncertain (" + Status + "): look at it again before speaking";
            }
        }
    }
}
