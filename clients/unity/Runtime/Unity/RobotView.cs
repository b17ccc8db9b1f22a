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

        void Awake()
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

        IEnumerator Start()
        {
            while (true)
            {
                var task = controller.Client.ListRobotsAsync();
                while (!task.IsCompleted) yield return null;
                if (!task.IsFaulted)
                {
                    foreach (var robot in task.Result)
                    {
                        if (robotId.Length > 0 && robot.RobotId != robotId) continue;
                        transform.localPosition = ImageTargetAnchor.ToUnity(robot.Pose.Position);
                        transform.localRotation = ImageTargetAnchor.ToUnity(robot.Pose.Rotation);
                        if (status != null) status.text = robot.Navigation != null ? robot.Navigation.Status : "idle";
                        break;
                    }
                }
                yield return new WaitForSeconds(controller.settings.robotPollSeconds);
            }
        }
    }
}
