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

        // Each capability, and its name in Package.appxmanifest (which Unity writes at the first build only).
        static readonly (PlayerSettings.WSACapability Setting, string InManifest)[] Capabilities =
        {
            (PlayerSettings.WSACapability.InternetClientServer, "internetClientServer"),             // talk to the backend
            (PlayerSettings.WSACapability.PrivateNetworkClientServer, "privateNetworkClientServer"), // ... on the lab's LAN
            (PlayerSettings.WSACapability.Microphone, "microphone"),                                 // voice commands
            (PlayerSettings.WSACapability.WebCam, "webcam"),                                         // Vuforia's image target
            (PlayerSettings.WSACapability.SpatialPerception, "spatialPerception"), // the device's spatial tracking, which Vuforia's extended tracking uses
            (PlayerSettings.WSACapability.GazeInput, "gazeInput"),                 // eye gaze: HandMenuBase opens on gaze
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
            // Only an http:// backend needs the insecure-HTTP setting: an https:// set-up validates clean as it is.
            var http = HttpBackends().ToList();
            if (http.Count > 0 && PlayerSettings.insecureHttpOption != InsecureHttpOption.AlwaysAllowed)
                yield return new Finding
                {
                    Problem = "A release build refuses " + http[0] + ": 'Allow downloads over HTTP' is " + PlayerSettings.insecureHttpOption +
                        (PlayerSettings.insecureHttpOption == InsecureHttpOption.NotAllowed ? "" : " (Development only passes a development build, not a release one)") +
                        ". Serve the backend over HTTPS (mrpos serve --tls, or the Caddy/nginx proxy) and put its https:// URL in MrposSettings, " +
                        "or, on a closed lab network, set it to Always allowed.",
                    Fix = () => PlayerSettings.insecureHttpOption = InsecureHttpOption.AlwaysAllowed,
                };
            foreach (var c in Capabilities)
                if (!PlayerSettings.WSA.GetCapability(c.Setting))
                {
                    var capability = c.Setting;
                    yield return new Finding
                    {
                        Problem = "UWP capability " + capability + " is off (Player ▸ Publishing Settings ▸ Capabilities).",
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
            foreach (var f in ManifestFindings()) yield return f;
            foreach (var f in SceneFindings()) yield return f;
            foreach (var f in XrFindings()) yield return f;
            foreach (var f in VuforiaFindings()) yield return f;
            // the UWP profile is what a HoloLens build starts with; MRTKProfile.Instance is the Standalone one
            // (and null until MRTK's settings asset has loaded), so it says nothing about the device
            if (MixedReality.Toolkit.MRTKSettings.ProfileForBuildTarget(BuildTargetGroup.WSA) == null)
                yield return new Finding { Problem = "No MRTK profile for UWP (Project Settings ▸ MRTK3 ▸ the UWP tab ▸ Profile: the default MRTKProfile), so on the HoloLens MRTK's subsystems (hands, speech) do not start." };
            if (Resources.Load<TMPro.TMP_Settings>("TMP Settings") == null)
                yield return new Finding { Problem = "TextMeshPro's essentials are not imported (Window ▸ TextMeshPro ▸ Import TMP Essential Resources)." };
            if (LayerMask.NameToLayer(BeaconLayer) < 0)
                yield return new Finding { Problem = "There is no '" + BeaconLayer + "' layer for beacon colliders (Project Settings ▸ Tags and Layers); " +
                    "put the beacon prefab on it so that Take, Go and Delete find the beacon under the hand ray." };
        }

        /// <summary>
        /// Unity keeps an existing Visual Studio solution's Package.appxmanifest, so a capability turned on
        /// after the first build never reaches the app: the manifest on disk is checked too.
        /// </summary>
        static IEnumerable<Finding> ManifestFindings()
        {
            var build = EditorUserBuildSettings.GetBuildLocation(BuildTarget.WSAPlayer);
            if (string.IsNullOrEmpty(build) || !System.IO.Directory.Exists(build)) yield break;
            foreach (var manifest in System.IO.Directory.GetFiles(build, "Package.appxmanifest", System.IO.SearchOption.AllDirectories))
            {
                var text = System.IO.File.ReadAllText(manifest);
                var missing = Capabilities.Select(c => c.InManifest).Where(name => !text.Contains("Name=\"" + name + "\"")).ToList();
                if (missing.Count > 0)
                    yield return new Finding
                    {
                        Problem = "The built app's " + manifest + " lacks " + string.Join(", ", missing) + ": Unity keeps a manifest that exists, so " +
                            "capabilities turned on since the first build are not in it. Delete that file (Unity writes it anew at the next build) " +
                            "or add them in Visual Studio (Package.appxmanifest ▸ Capabilities).",
                    };
            }
        }

        static IEnumerable<Finding> VuforiaFindings()
        {
#if MRPOS_VUFORIA
            foreach (var anchor in UnityEngine.Object.FindObjectsOfType<ImageTargetAnchor>(true))
                if (anchor.GetComponentInParent<Vuforia.ObserverBehaviour>(true) == null)
                    yield return new Finding
                    {
                        Problem = "ImageTargetAnchor on '" + anchor.name + "' is not under a Vuforia Image Target, so it is never tracked and nothing is sent. " +
                            "GameObject ▸ Vuforia Engine ▸ Image Target makes one; drag '" + anchor.name + "' (with its children) onto it and zero its local position and rotation (README, section 5).",
                    };
#else
            bool fixedRig = UnityEngine.Object.FindObjectsOfType<ImageTargetAnchor>(true).Any(a => a.fixedMarkerOnDevice);
            if (!fixedRig)
                yield return new Finding
                {
                    Problem = "Vuforia Engine is not in the project: on the HoloLens the marker cannot be tracked, so MRPoS sends nothing (beacons would land in the frame the app started in). " +
                        "Install Vuforia Engine 10 (README, section 5), or, for a rig whose app always starts at the marker, tick ImageTargetAnchor ▸ Fixed Marker On Device.",
                };
#endif
            yield break;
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
