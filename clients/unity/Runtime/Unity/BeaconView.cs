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

        void Awake()
        {
            if (renderers != null && renderers.Length > 0) return;
            // No model assigned: a disc and an arrow toward +z (the beacon's facing), with a collider for the ray.
            var disc = GameObject.CreatePrimitive(PrimitiveType.Cylinder);
            disc.transform.SetParent(transform, false);
            disc.transform.localScale = new Vector3(0.3f, 0.01f, 0.3f);
            var arrow = GameObject.CreatePrimitive(PrimitiveType.Cube);
            arrow.transform.SetParent(transform, false);
            arrow.transform.localPosition = new Vector3(0, 0.03f, 0.2f);
            arrow.transform.localScale = new Vector3(0.05f, 0.03f, 0.4f);
            Destroy(arrow.GetComponent<Collider>());
            int layer = LayerMask.NameToLayer("MRPoS Beacons");
            if (layer >= 0) gameObject.layer = disc.layer = layer;
            renderers = new[] { disc.GetComponent<Renderer>(), arrow.GetComponent<Renderer>() };
        }

        public void Show(Beacon beacon)
        {
            BeaconId = beacon.Id;
            Place(beacon.Position, beacon.Rotation);
            SetAlpha(1f);
        }

        public void ShowCandidate(Vec3 position, Quat rotation)
        {
            BeaconId = null;
            // The preview follows the floor hit; were it hit by the ray itself it would creep toward the user.
            foreach (var c in GetComponentsInChildren<Collider>()) c.enabled = false;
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
