using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>
    /// What the server heard and why it did what it did, on a small panel that stays in view: it drifts
    /// after the head only when the head has turned away, so it does not swim while being read.
    /// </summary>
    public class StatusPanel : MonoBehaviour
    {
        [Tooltip("Optional: a text of your own; without one a TextMeshPro text is made")]
        public TMPro.TMP_Text text;
        public float distance = 1.2f;
        public float below = 0.25f;
        [Tooltip("Degrees the head may turn away before the panel follows")]
        public float slackDegrees = 25f;
        public float followSpeed = 4f;

        void Awake() { EnsureText(); }

        // Unity does not order Awake across objects: the controller may show something before this Awake ran.
        void EnsureText()
        {
            if (text != null) return;
            var t = new GameObject("Text").AddComponent<TMPro.TextMeshPro>();
            t.transform.SetParent(transform, false);
            t.fontSize = 0.6f;
            t.alignment = TMPro.TextAlignmentOptions.TopLeft;
            t.rectTransform.sizeDelta = new Vector2(0.6f, 0.2f);
            text = t;
        }

        public void Show(string message)
        {
            EnsureText();
            text.text = message;
        }

        void LateUpdate()
        {
            var head = Camera.main;
            if (head == null) return;
            var h = head.transform;
            var forward = Vector3.ProjectOnPlane(h.forward, Vector3.up).normalized;
            if (forward.sqrMagnitude < 1e-6f) return;  // looking straight up or down: stay put
            var wanted = h.position + forward * distance + Vector3.down * below;
            var toPanel = Vector3.ProjectOnPlane(transform.position - h.position, Vector3.up);
            if (Vector3.Angle(toPanel, forward) > slackDegrees || toPanel.magnitude > 2 * distance)
                transform.position = Vector3.Lerp(transform.position, wanted, 1 - Mathf.Exp(-followSpeed * Time.deltaTime));
            transform.rotation = Quaternion.LookRotation(transform.position - h.position, Vector3.up);
        }
    }
}
