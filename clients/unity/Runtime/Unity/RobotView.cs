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
