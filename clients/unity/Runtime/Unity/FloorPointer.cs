using MRPoS.Core;
using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>
    /// Where the user points on the floor, in the image target's frame. Assign the MRTK3 hand ray's (or the
    /// gaze's) transform as <see cref="raySource"/>; the spatial mesh or a floor plane must be on <see cref="floorLayers"/>.
    /// </summary>
    public class FloorPointer : MonoBehaviour
    {
        public Transform raySource;
        public ImageTargetAnchor anchor;
        public LayerMask floorLayers = ~0;
        public LayerMask beaconLayers = ~0;
        public float maxDistance = 10f;

        /// <summary>The floor hit in the target frame, or null when the ray hits no floor.</summary>
        public Vec3? FloorHit()
        {
            RaycastHit hit;
            if (raySource == null || !Physics.Raycast(raySource.position, raySource.forward, out hit, maxDistance, floorLayers))
                return null;
            return anchor.WorldToTarget(hit.point);
        }

        /// <summary>The beacon the ray hits now (its BeaconView's id), for Take, Go and Delete.</summary>
        public string BeaconUnderRay()
        {
            RaycastHit hit;
            if (raySource == null || !Physics.Raycast(raySource.position, raySource.forward, out hit, maxDistance, beaconLayers))
                return null;
            var view = hit.collider.GetComponentInParent<BeaconView>();
            return view != null ? view.BeaconId : null;
        }
    }
}
