using MRPoS.Core;
using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>
    /// An MR-beacon: the persistent marker with its facing arrow, or (candidate) the semi-transparent preview
    /// that follows the pointer in Add mode. Give the prefab a collider on the beacon layer so Take/Go/Delete can hit it.
    /// </summary>
    public class BeaconView : MonoBehaviour
    {
        public string BeaconId { get; private set; }
        public Renderer[] renderers;
        [Range(0, 1)] public float candidateAlpha = 0.35f;

        public void Show(Beacon beacon)
        {
            BeaconId = beacon.Id;
            Place(beacon.Position, beacon.Rotation);
            SetAlpha(1f);
        }

        public void ShowCandidate(Vec3 position, Quat rotation)
        {
            BeaconId = null;
            Place(position, rotation);
            SetAlpha(candidateAlpha);
        }

        void Place(Vec3 position, Quat rotation)
        {
            // Parented under the ImageTargetAnchor: API coordinates are local coordinates.
            transform.localPosition = ImageTargetAnchor.ToUnity(position);
            transform.localRotation = ImageTargetAnchor.ToUnity(rotation);
        }

        void SetAlpha(float a)
        {
            foreach (var r in renderers)
            {
                var c = r.material.color;
                r.material.color = new Color(c.r, c.g, c.b, a);
            }
        }
    }
}
