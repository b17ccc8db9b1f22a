using System.Collections.Generic;
using System.Text;
using UnityEditor;
using UnityEngine;

namespace MRPoS.Editor
{
    /// <summary>MRPoS ▸ Validate Project: what a HoloLens 2 build of MRPoS needs, each with how to fix it.</summary>
    public static class ValidateProject
    {
        public const string BeaconLayer = "MRPoS Beacons";

        static readonly PlayerSettings.WSACapability[] Capabilities =
        {
            PlayerSettings.WSACapability.InternetClientServer,      // talk to the backend
            PlayerSettings.WSACapability.PrivateNetworkClientServer, // ... on the lab's LAN
            PlayerSettings.WSACapability.Microphone,                 // voice commands
            PlayerSettings.WSACapability.WebCam,                     // Vuforia's image target
            PlayerSettings.WSACapability.SpatialPerception,          // the floor and hand tracking
        };

        [MenuItem("MRPoS/Validate Project")]
        public static void Run()
        {
            var problems = Check();
            if (problems.Count == 0)
            {
                EditorUtility.DisplayDialog("MRPoS", "The project is ready for MRPoS on HoloLens 2.", "OK");
                return;
            }
            var text = new StringBuilder();
            foreach (var p in problems) text.AppendLine("• " + p);
            Debug.LogWarning("MRPoS ▸ Validate Project:\n" + text);
            EditorUtility.DisplayDialog("MRPoS: " + problems.Count + " to fix", text.ToString(), "OK");
        }

        public static List<string> Check()
        {
            var problems = new List<string>();
            if (PlayerSettings.insecureHttpOption == InsecureHttpOption.NotAllowed)
                problems.Add("Plain HTTP is refused (Player ▸ Other Settings ▸ Allow downloads over HTTP). Serve the backend over " +
                             "HTTPS (mrpos serve --tls, or the Caddy/nginx proxy) and use an https:// URL, or allow HTTP for a closed lab network.");
            foreach (var c in Capabilities)
                if (!PlayerSettings.WSA.GetCapability(c))
                    problems.Add("UWP capability " + c + " is off (Player ▸ Publishing Settings ▸ Capabilities).");
            if (Resources.Load<TMPro.TMP_Settings>("TMP Settings") == null)
                problems.Add("TextMeshPro's essentials are not imported (Window ▸ TextMeshPro ▸ Import TMP Essential Resources).");
            if (LayerMask.NameToLayer(BeaconLayer) < 0)
                problems.Add("There is no '" + BeaconLayer + "' layer for beacon colliders (Project Settings ▸ Tags and Layers); " +
                             "put the beacon prefab on it so that Take, Go and Delete find the beacon under the hand ray.");
            return problems;
        }
    }
}
