using MRPoS.Core;
using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>
    /// Put this on the Vuforia ImageTarget (or a child at its origin): all MR content is parented here, so
    /// positions from the API (image-target frame) are simply local positions under this transform.
    /// </summary>
    public class ImageTargetAnchor : MonoBehaviour
    {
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
