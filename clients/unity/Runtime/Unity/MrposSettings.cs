using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>Where the backend is and which token the headset uses. Create one per deployment; keep it out of git.</summary>
    [CreateAssetMenu(menuName = "MRPoS/Settings", fileName = "MrposSettings")]
    public class MrposSettings : ScriptableObject
    {
        [Tooltip("e.g. https://mrpos.lab.example or http://192.168.1.20:8000")]
        public string backendUrl = "http://127.0.0.1:8000";
        [Tooltip("mrpos token create --role headset --name hololens-1 (the last line it prints)")]
        public string token = "";
        [Tooltip("Seconds between GET /v1/robots polls")]
        public float robotPollSeconds = 0.2f;
        [Tooltip("The printed marker's width in metres, as measured with a ruler; 0: not checked. Vuforia's Image Target must say the same, or every beacon is off by the ratio")]
        public float markerWidthMetres = 0f;
        [Tooltip("The server's keep-alive interval on the event stream (mrpos serve --sse-ping-s, 15 by default): a stream silent for two of them and 5 s is reconnected")]
        public float streamPingSeconds = 15f;
    }
}
