using MixedReality.Toolkit;
using MixedReality.Toolkit.Input;
using MRPoS.Core;
using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>
    /// Where the user points on the floor, in the image target's frame: the MRTK3 hand ray
    /// (<see cref="MRTKRayInteractor"/>) intersected with the target's floor plane (y = 0 under the
    /// ImageTargetAnchor). No colliders are involved, so the ray cannot catch the preview beacon that
    /// follows it, a hand or the UI. An untracked hand points nowhere.
    /// </summary>
    public class FloorPointer : MonoBehaviour
    {
        [Tooltip("The MRTK3 far ray of the pointing hand (MRTK XR Rig ▸ Right Hand ▸ Far Ray); empty: the rig's ray of the hand below")]
        public MRTKRayInteractor interactor;
        public Handedness hand = Handedness.Right;
        public ImageTargetAnchor anchor;
        public float maxDistance = 10f;

        void Start()
        {
            if (interactor != null) return;
            // The rig is a prefab instance, so the sample scene cannot reference its ray; look it up instead.
            foreach (var ray in FindObjectsByType<MRTKRayInteractor>(FindObjectsInactive.Include, FindObjectsSortMode.None))
            {
                if ((((IHandedInteractor)ray).Handedness & hand) != 0) { interactor = ray; break; }
            }
            if (interactor == null) Debug.LogWarning("FloorPointer: no MRTKRayInteractor for the " + hand + " hand in the scene (add the MRTK XR Rig)");
        }

        bool Tracked
        {
            get
            {
                if (interactor == null || !interactor.isActiveAndEnabled) return false;
                var controller = interactor.xrController;  // the hand's XRI controller
                // inputTrackingState is in every XRI 2.x (isTracked came only with 2.4.0); MRTK reads it this way
                return controller == null || controller.currentControllerState == null
                    || controller.currentControllerState.inputTrackingState.HasPositionAndRotation();
            }
        }

        /// <summary>The floor hit in the target frame, or null when the hand is untracked or points above the horizon.</summary>
        public Vec3? FloorHit()
        {
            if (!Tracked || anchor == null) return null;
            var origin = interactor.rayOriginTransform;
            var ray = new Ray(origin.position, origin.forward);
            var floor = new Plane(anchor.transform.up, anchor.transform.position);
            float enter;
            if (!floor.Raycast(ray, out enter) || enter > maxDistance) return null;
            var local = anchor.WorldToTarget(ray.GetPoint(enter));
            return new Vec3(local.X, 0, local.Z);
        }

        /// <summary>
        /// The hand's air tap is held (the pinch that selects), aimed at nothing the ray can select: a pinch on
        /// a hand-menu button is that button's, not a placement on the floor behind it.
        /// </summary>
        public bool Pinched
        {
            get { return Tracked && interactor.isSelectActive && !interactor.hasSelection; }
        }

        /// <summary>The beacon the ray is on now (from the interactor's own 3D raycast), for Take, Go and Delete.</summary>
        public string BeaconUnderRay()
        {
            if (!Tracked) return null;
            RaycastHit hit;
            if (!interactor.TryGetCurrent3DRaycastHit(out hit) || hit.collider == null) return null;
            var view = hit.collider.GetComponentInParent<BeaconView>();
            return view != null && view.BeaconId != null ? view.BeaconId : null;
        }
    }
}
