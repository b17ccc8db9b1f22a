using MRPoS.Core;
using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>An MR-label: the name panel above its stand on the floor, at the label's position.</summary>
    public class LabelView : MonoBehaviour
    {
        public TMPro.TMP_Text namePanel;
        public Transform stand;

        void Awake()
        {
            if (namePanel != null) return;
            // No panel assigned: a TextMeshPro name, readable from 2-3 m.
            var text = new GameObject("Name").AddComponent<TMPro.TextMeshPro>();
            text.transform.SetParent(transform, false);
            text.fontSize = 1.2f;
            text.alignment = TMPro.TextAlignmentOptions.Center;
            text.rectTransform.sizeDelta = new Vector2(1.5f, 0.3f);
            namePanel = text;
        }

        public void Show(Label label)
        {
            transform.localPosition = ImageTargetAnchor.ToUnity(label.Position);
            if (namePanel != null) namePanel.text = label.Name;
            if (stand != null)
            {
                // The stand reaches from the floor (y = 0 of the target) up to the panel.
                float h = Mathf.Max(0.01f, (float)label.Position.Y);
                stand.localScale = new Vector3(stand.localScale.x, h, stand.localScale.z);
                stand.localPosition = new Vector3(0, -h / 2, 0);
            }
        }
    }
}
