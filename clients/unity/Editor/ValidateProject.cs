using System;
using System.Collections.Generic;
using System.Linq;
using System.Text;
using MRPoS.Unity;
using UnityEditor;
using UnityEngine;

namespace MRPoS.Editor
{
    /// <summary>
    /// MRPoS ▸ Validate Project: what a HoloLens 2 build of MRPoS needs, each with how to fix it;
    /// MRPoS ▸ Fix Project Settings applies the fixes that are plain settings.
    /// </summary>
    public static class ValidateProject
    {
        public const string BeaconLayer = "MRPoS Beacons";
        const string SampleScene = "HandMenuScene";

        static readonly PlayerSettings.WSACapability[] Capabilities =
        {
            PlayerSettings.WSACapability.InternetClientServer,      // talk to the backend
            PlayerSettings.WSACapability.PrivateNetworkClientServer, // ... on the lab's LAN
            PlayerSettings.WSACapability.Microphone,                 // voice commands
            PlayerSettings.WSACapability.WebCam,                     // Vuforia's image target
            PlayerSettings.WSACapability.SpatialPerception,          // the device's spatial tracking, which Vuforia's extended tracking uses
            PlayerSettings.WSACapability.GazeInput,                  // eye gaze: HandMenuBase opens on gaze
        };

        sealed class Finding
        {
            public string Problem;
            public Action Fix;  // null: a person has to do it
        }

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

        [MenuItem("MRPoS/Fix Project Settings")]
        public static void FixAll()
        {
            var fixable = Findings().Where(f => f.Fix != null).ToList();
            foreach (var f in fixable) f.Fix();
            AssetDatabase.SaveAssets();
            var left = Check();
            EditorUtility.DisplayDialog("MRPoS", "Fixed " + fixable.Count + "; " + left.Count + " left for you" +
                (left.Count > 0 ? ":\n• " + string.Join("\n• ", left) : "."), "OK");
        }

        public static List<string> Check() { return Findings().Select(f => f.Problem).ToList(); }

        static IEnumerable<Finding> Findings()
        {
            if (PlayerSettings.insecureHttpOption == InsecureHttpOption.NotAllowed)
                yield return new Finding { Problem = "Plain HTTP is refused (Player ▸ Other Settings ▸ Allow downloads over HTTP). Serve the backend over " +
                    "HTTPS (mrpos serve --tls, or the Caddy/nginx proxy) and use an https:// URL, or allow HTTP for a closed lab network." };
            var http = HttpBackends().ToList();
            if (http.Count > 0 && PlayerSettings.insecureHttpOption != InsecureHttpOption.AlwaysAllowed)
                yield return new Finding
                {
                    Problem = "A release build refuses " + http[0] + ": 'Allow downloads over HTTP' is " + PlayerSettings.insecureHttpOption +
                        " (Development only passes a development build, not a release one). Use https://, or set it to Always allowed.",
                    Fix = () => PlayerSettings.insecureHttpOption = InsecureHttpOption.AlwaysAllowed,
                };
            foreach (var c in Capabilities)
                if (!PlayerSettings.WSA.GetCapability(c))
                {
                    var capability = c;
                    yield return new Finding
                    {
                        Problem = "UWP capability " + c + " is off (Player ▸ Publishing Settings ▸ Capabilities).",
                        Fix = () => PlayerSettings.WSA.SetCapability(capability, true),
                    };
                }
            if (PlayerSettings.GetScriptingBackend(BuildTargetGroup.WSA) != ScriptingImplementation.IL2CPP)
                yield return new Finding
                {
                    Problem = "UWP's scripting backend is not IL2CPP (Player ▸ Other Settings ▸ Scripting Backend): HoloLens 2 builds need it.",
                    Fix = () => PlayerSettings.SetScriptingBackend(BuildTargetGroup.WSA, ScriptingImplementation.IL2CPP),
                };
            if (EditorUserBuildSettings.wsaArchitecture != "ARM64")
                yield return new Finding
                {
                    Problem = "The UWP architecture is " + EditorUserBuildSettings.wsaArchitecture + ", not ARM64 (File ▸ Build Settings): HoloLens 2 is ARM64.",
                    Fix = () => EditorUserBuildSettings.wsaArchitecture = "ARM64",
                };
            foreach (var f in SceneFindings()) yield return f;
            foreach (var f in XrFindings()) yield return f;
            if (MixedReality.Toolkit.MRTKProfile.Instance == null)
                yield return new Finding { Problem = "No MRTK profile for the build target (Project Settings ▸ MRTK3 ▸ UWP ▸ Profile: the default MRTKProfile), so MRTK's subsystems (hands, speech) do not start." };
            if (Resources.Load<TMPro.TMP_Settings>("TMP Settings") == null)
                yield return new Finding { Problem = "TextMeshPro's essentials are not imported (Window ▸ TextMeshPro ▸ Import TMP Essential Resources)." };
            if (LayerMask.NameToLayer(BeaconLayer) < 0)
                yield return new Finding { Problem = "There is no '" + BeaconLayer + "' layer for beacon colliders (Project Settings ▸ Tags and Layers); " +
                    "put the beacon prefab on it so that Take, Go and Delete find the beacon under the hand ray." };
        }

        static IEnumerable<string> HttpBackends()
        {
            foreach (var guid in AssetDatabase.FindAssets("t:" + typeof(MrposSettings).Name))
            {
                var settings = AssetDatabase.LoadAssetAtPath<MrposSettings>(AssetDatabase.GUIDToAssetPath(guid));
                if (settings != null && settings.backendUrl.StartsWith("http://", StringComparison.OrdinalIgnoreCase))
                    yield return settings.backendUrl;
            }
        }

        static IEnumerable<Finding> SceneFindings()
        {
            var inBuild = EditorBuildSettings.scenes.Where(s => s.enabled).Select(s => s.path).ToList();
            foreach (var guid in AssetDatabase.FindAssets(SampleScene + " t:Scene"))
            {
                var path = AssetDatabase.GUIDToAssetPath(guid);
                if (inBuild.Count == 0 || (!inBuild.Contains(path) && inBuild.All(p => !p.EndsWith("/" + SampleScene + ".unity"))))
                    yield return new Finding
                    {
                        Problem = "The sample scene " + path + " is not in the build (File ▸ Build Settings ▸ Scenes In Build); a build would start " +
                            (inBuild.Count == 0 ? "nothing." : inBuild[0] + "."),
                        Fix = () => EditorBuildSettings.scenes = new[] { new EditorBuildSettingsScene(path, true) }
                            .Concat(EditorBuildSettings.scenes.Where(s => s.path != path)).ToArray(),
                    };
                yield break;
            }
            if (inBuild.Count == 0)
                yield return new Finding { Problem = "No scene is in the build (File ▸ Build Settings ▸ Scenes In Build)." };
        }

        static IEnumerable<Finding> XrFindings()
        {
#if MRPOS_XR_MANAGEMENT
            var general = UnityEditor.XR.Management.XRGeneralSettingsPerBuildTarget.XRGeneralSettingsForBuildTarget(BuildTargetGroup.WSA);
            var loaders = general != null && general.Manager != null ? general.Manager.activeLoaders : null;
            if (loaders == null || !loaders.Any(l => l != null && l.GetType().Name == "OpenXRLoader"))
                yield return new Finding { Problem = "OpenXR is not the XR plug-in for UWP (Project Settings ▸ XR Plug-in Management ▸ UWP ▸ tick OpenXR)." };
#else
            yield return new Finding { Problem = "XR Plug-in Management is not installed: install the OpenXR plug-in with the Mixed Reality Feature Tool." };
#endif
#if MRPOS_OPENXR
            var openxr = UnityEngine.XR.OpenXR.OpenXRSettings.GetSettingsForBuildTargetGroup(BuildTargetGroup.WSA);
            bool hololens = openxr != null && openxr.GetFeatures().Any(f => f.enabled && f.GetType().Name.Contains("HoloLens"));
            if (!hololens)
                yield return new Finding { Problem = "OpenXR for UWP does not have the Microsoft HoloLens feature group on (Project Settings ▸ XR Plug-in Management ▸ OpenXR ▸ UWP ▸ Feature Groups ▸ Microsoft HoloLens)." };
#endif
        }
    }
}
