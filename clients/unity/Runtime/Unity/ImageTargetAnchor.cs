using MRPoS.Core;
using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>
    /// Put this on the Vuforia ImageTarget (or a child at its origin): all MR content is parented here, so
    /// positions from the API (image-target frame) are simply local positions under this transform. It also
    /// says whether the target is tracked: with Vuforia in the project (MRPOS_VUFORIA, defined by the
    /// assembly when com.ptc.vuforia.engine is installed) from the ObserverBehaviour above it. Without it
    /// the frame is the head's start frame: taken as tracked in the editor's play mode, refused on a device
    /// (TrackerlessPolicy) unless <see cref="fixedMarkerOnDevice"/> says the rig starts the app at the marker.
    /// </summary>
    public class ImageTargetAnchor : MonoBehaviour
    {
        [Tooltip("Without Vuforia in the project, on a device: the app always starts at the marker, so the start frame is the marker's. Off: nothing is sent (the usual case: add Vuforia)")]
        public bool fixedMarkerOnDevice = false;

        public TargetTracking Tracking { get; private set; }
        /// <summary>The width the tracker takes the marker to be, in metres; 0 when it does not say.</summary>
        public float TargetWidthMetres { get; private set; }
        /// <summary>The frame's world scale: 1 unless the target (or a parent) is scaled.</summary>
        public float FrameScale { get { return transform.lossyScale.x; } }

#if MRPOS_VUFORIA
        Vuforia.ObserverBehaviour _observer;

        void Awake()
        {
            _observer = GetComponentInParent<Vuforia.ObserverBehaviour>();
            if (_observer == null)
            {
                Debug.LogWarning("ImageTargetAnchor: no Vuforia ObserverBehaviour on this object or above it; commands wait for one");
                return;
            }
            _observer.OnTargetStatusChanged += OnTargetStatusChanged;
            OnTargetStatusChanged(_observer, _observer.TargetStatus);
            var image = _observer as Vuforia.ImageTargetBehaviour;
            if (image != null) TargetWidthMetres = image.GetSize().x;
        }

        void OnDestroy()
        {
            if (_observer != null) _observer.OnTargetStatusChanged -= OnTargetStatusChanged;
        }

        void OnTargetStatusChanged(Vuforia.ObserverBehaviour observer, Vuforia.TargetStatus status)
        {
            switch (status.Status)
            {
                case Vuforia.Status.TRACKED: Tracking = TargetTracking.Tracked; break;
                case Vuforia.Status.EXTENDED_TRACKED: Tracking = TargetTracking.ExtendedTracked; break;
                case Vuforia.Status.LIMITED: Tracking = TargetTracking.Limited; break;
                default: Tracking = Tracking == TargetTracking.NotSeen ? TargetTracking.NotSeen : TargetTracking.Lost; break;
            }
        }
#else
        void Awake()
        {
            Tracking = TrackerlessPolicy.Status(Application.isEditor, fixedMarkerOnDevice);
        }
#endif

        public TargetPose Pose
        {
            get
            {
                var p = transform.position;
                var r = transform.rotation;
                return new TargetPose(new Vec3(p.x, p.y, p.z), new Quat(r.x, r.y, r.z, r.w));
            }
        }

        public Vec3 WorldToTarget(Vector3 world)
        {
            var local = transform.InverseTransformPoint(world);
            return new Vec3(local.x, local.y, local.z);
        }

        public static Vector3 ToUnity(Vec3 v) { return new Vector3((float)v.X, (float)v.Y, (float)v.Z); }
        public static Quaternion ToUnity(Quat q) { return new Quaternion((float)q.X, (float)q.Y, (float)q.Z, (float)q.W); }
    }
}
