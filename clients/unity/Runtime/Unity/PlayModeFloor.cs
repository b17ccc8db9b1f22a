using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>
    /// In the editor there is no real floor to see: a translucent plane at the image target's y = 0 shows
    /// where the floor ray lands. It has no collider (the pointer intersects the plane mathematically) and
    /// is not made in a player build.
    /// </summary>
    public class PlayModeFloor : MonoBehaviour
    {
        public float sizeMetres = 10f;

        void Start()
        {
            if (!Application.isEditor) return;
            var plane = GameObject.CreatePrimitive(PrimitiveType.Plane);  // 10 m x 10 m at scale 1
            plane.name = "Play-mode floor";
            plane.transform.SetParent(transform, false);
            plane.transform.localScale = Vector3.one * (sizeMetres / 10f);
            Destroy(plane.GetComponent<Collider>());
            var r = plane.GetComponent<Renderer>();
            r.material.color = new Color(0.5f, 0.55f, 0.6f, 0.35f);
        }
    }
}
