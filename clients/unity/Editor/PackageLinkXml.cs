using System.IO;
using UnityEditor;
using UnityEditor.Build;
using UnityEditor.Build.Reporting;
using UnityEditor.UnityLinker;

namespace MRPoS.Editor
{
    /// <summary>
    /// Unity reads link.xml files only under Assets/, never inside a package: this hands the linker the
    /// package's own Runtime/link.xml at every IL2CPP build, so DataContractJsonSerializer keeps what it
    /// reaches by reflection. (Chosen over switching to Newtonsoft's package: MRPoS.Core keeps no
    /// dependency beyond .NET's own, and runs unchanged in the tests outside Unity.)
    /// </summary>
    class PackageLinkXml : IUnityLinkerProcessor
    {
        // Runtime/link.xml.meta's guid: found wherever the package lives (registry, git, embedded, local path)
        const string LinkXmlGuid = "ac1dd973ea8f34d01a899971c5afffa3";

        public int callbackOrder { get { return 0; } }

        public string GenerateAdditionalLinkXmlFile(BuildReport report, UnityLinkerBuildPipelineData data)
        {
            var path = AssetDatabase.GUIDToAssetPath(LinkXmlGuid);
            if (string.IsNullOrEmpty(path))
            {
                UnityEngine.Debug.LogError("MRPoS: the package's Runtime/link.xml is missing; IL2CPP may strip the JSON models");
                return null;
            }
            return Path.GetFullPath(path);
        }
    }
}
