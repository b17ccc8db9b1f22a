using System.Collections;
using MRPoS.Core;
using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>Draws the robot where its daemon last said it is (GET /v1/robots), under the image target.</summary>
    public class RobotView : MonoBehaviour
    {
        public MrposController controller;
        public string robotId = "";  // empty: the first robot listed
        public TMPro.TMP_Text status;

        bool _placed;  // drawn only once a pose came: before that it would stand at the marker, a robot that is not there

        void Awake()
        {
            Build();
            Visible(false);
        }

        void Visible(bool on)
        {
            foreach (var r in GetComponentsInChildren<Renderer>(true))
                if (r.GetComponent<TMPro.TMP_Text>() == null) r.enabled = on;
        }

        void Build()
        {
            if (GetComponentInChildren<Renderer>() != null) return;
            // No model assigned: a Kachaka-sized body with a nose along +z (the robot's heading) and its status above.
            var body = GameObject.CreatePrimitive(PrimitiveType.Cylinder);
            body.transform.SetParent(transform, false);
            body.transform.localScale = new Vector3(0.39f, 0.06f, 0.39f);
            body.transform.localPosition = new Vector3(0, 0.06f, 0);
            var nose = GameObject.CreatePrimitive(PrimitiveType.Cube);
            nose.transform.SetParent(transform, false);
            nose.transform.localScale = new Vector3(0.06f, 0.04f, 0.12f);
            nose.transform.localPosition = new Vector3(0, 0.1f, 0.2f);
            foreach (var c in GetComponentsInChildren<Collider>()) Destroy(c);  // the floor ray must not stop on it
            if (status == null)
            {
                var text = new GameObject("Status").AddComponent<TMPro.TextMeshPro>();
                text.transform.SetParent(transform, false);
                text.transform.localPosition = new Vector3(0, 0.45f, 0);
                text.fontSize = 0.8f;
                text.alignment = TMPro.TextAlignmentOptions.Center;
                text.rectTransform.sizeDelta = new Vector2(1f, 0.2f);
                status = text;
            }
        }

        /// <summary>What the tag above the robot says; an old pose says so instead of passing for the robot's place.</summary>
        public static string Describe(Robot robot)
        {
            var doing = robot.Navigation != null ? robot.Navigation.Status : "idle";
            var condition = RobotCondition.Describe(robot);
            var line = robot.Stale && robot.AgeS.HasValue ? "last seen " + robot.AgeS.Value.ToString("0") + " s ago (" + doing + ")" : doing;
            return condition.Length > 0 ? line + "\n" + condition : line;
        }

        bool _dimmed;
        readonly System.Collections.Generic.Dictionary<Renderer, Color> _colours = new System.Collections.Generic.Dictionary<Renderer, Color>();

        void Dim(bool stale)
        {
            if (stale == _dimmed) return;
            _dimmed = stale;
            foreach (var r in GetComponentsInChildren<Renderer>())
            {
                if (r.GetComponent<TMPro.TMP_Text>() != null) continue;  // the tag says why in words
                Color own;
                if (!_colours.TryGetValue(r, out own)) _colours[r] = own = r.material.color;
                r.material.color = stale ? new Color(own.r * 0.4f, own.g * 0.4f, own.b * 0.4f, own.a) : own;
            }
        }

        IEnumerator Start()
        {
            while (true)
            {
                var task = controller.Client.ListRobotsAsync();
                while (!task.IsCompleted) yield return null;
                if (task.IsFaulted)
                {
                    // the server unreachable: where the robot was is no longer known, and the tag says so
                    var why = task.Exception.GetBaseException().Message;
                    if (status != null) status.text = _placed ? "offline: " + why : "";
                    Dim(true);
                }
                else
                {
                    Robot seen = null;
                    foreach (var robot in task.Result)
                        if (robotId.Length == 0 || robot.RobotId == robotId) { seen = robot; break; }
                    if (seen != null && seen.Pose == null && status != null) status.text = Describe(seen);  // not localised: no place to draw it
                    else if (seen != null)
                    {
                        transform.localPosition = ImageTargetAnchor.ToUnity(seen.Pose.Position);
                        transform.localRotation = ImageTargetAnchor.ToUnity(seen.Pose.Rotation);
                        if (!_placed) Visible(_placed = true);
                        if (status != null) status.text = Describe(seen);
                        Dim(seen.Stale);
                    }
                    else if (status != null && !_placed) status.text = "";
                }
                yield return new WaitForSeconds(controller.settings.robotPollSeconds);
            }
        }
    }
}
