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
        [Tooltip("A material already in its transparent mode (the sample's BeaconPreview): a player build keeps only the shader variants some material uses, so switching an opaque one to Fade at run time can stay opaque on the device")]
        public Material candidateMaterial;
        bool? _asCandidate;  // what the colliders and materials are set up for; null: not yet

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
            if (_asCandidate != false) SetAlpha(1f);
            _asCandidate = false;
        }

        /// <summary>Called every frame while the preview follows the pointer: only the pose changes per frame.</summary>
        public void ShowCandidate(Vec3 position, Quat rotation)
        {
            BeaconId = null;
            Place(position, rotation);
            if (_asCandidate == true) return;
            _asCandidate = true;
            // The preview follows the floor hit; were it hit by the ray itself it would creep toward the user.
            foreach (var c in GetComponentsInChildren<Collider>()) c.enabled = false;
            if (candidateMaterial != null)
                foreach (var r in renderers) r.sharedMaterial = candidateMaterial;
            else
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
                var m = r.material;  // this renderer's own copy
                Blend(m, a < 1f);
                var c = m.color;
                m.color = new Color(c.r, c.g, c.b, a);
            }
        }

        /// <summary>
        /// Alpha shows only on a material that blends: the default (opaque) one is switched to its shader's
        /// transparent mode — URP Lit's Surface Type, the built-in Standard and MRTK Graphics Tools Standard's
        /// Rendering Mode "Fade" — and back.
        /// </summary>
        static void Blend(Material m, bool on)
        {
            if (m.HasProperty("_Surface"))
            {
                m.SetFloat("_Surface", on ? 1f : 0f);
                if (on) m.EnableKeyword("_SURFACE_TYPE_TRANSPARENT"); else m.DisableKeyword("_SURFACE_TYPE_TRANSPARENT");
            }
            else if (m.HasProperty("_Mode"))
            {
                m.SetFloat("_Mode", on ? 2f : 0f);
                if (on) m.EnableKeyword("_ALPHABLEND_ON"); else m.DisableKeyword("_ALPHABLEND_ON");
            }
            else return;  // a shader of its own: its own alpha
            m.SetOverrideTag("RenderType", on ? "Transparent" : "Opaque");
            if (m.HasProperty("_SrcBlend")) m.SetInt("_SrcBlend", (int)(on ? UnityEngine.Rendering.BlendMode.SrcAlpha : UnityEngine.Rendering.BlendMode.One));
            if (m.HasProperty("_DstBlend")) m.SetInt("_DstBlend", (int)(on ? UnityEngine.Rendering.BlendMode.OneMinusSrcAlpha : UnityEngine.Rendering.BlendMode.Zero));
            if (m.HasProperty("_ZWrite")) m.SetInt("_ZWrite", on ? 0 : 1);
            m.renderQueue = on ? (int)UnityEngine.Rendering.RenderQueue.Transparent : -1;
        }
    }
}
