using System.Collections.Generic;
using MRPoS.Core;
using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>
    /// Glue: voice onset starts the pointer sampler, the finished command goes to POST /v1/interactions in the
    /// hand menu's mode, and the answer updates the beacons shown. The logic lives in MRPoS.Core.
    /// </summary>
    public class MrposController : MonoBehaviour
    {
        public MrposSettings settings;
        public ImageTargetAnchor anchor;
        public MicrophoneCapture microphone;
        public FloorPointer pointer;
        public BeaconView beaconPrefab;
        public LabelView labelPrefab;
        public BeaconView candidate;  // the semi-transparent preview in Add mode

        public MrposClient Client { get; private set; }
        public InteractionStateMachine Machine { get; private set; }
        readonly PointerSampler _sampler = new PointerSampler();
        readonly Dictionary<string, BeaconView> _beacons = new Dictionary<string, BeaconView>();

        async void Awake()
        {
            Machine = new InteractionStateMachine();
            Client = new MrposClient(new UnityWebRequestTransport(settings.backendUrl), settings.token);
            microphone.VoiceStarted += () => { if (Machine.Listening) _sampler.Start(Time.timeAsDouble); };
            microphone.CommandFinished += OnCommand;
            foreach (var label in await Client.ListLabelsAsync())
                Instantiate(labelPrefab, anchor.transform).Show(label);
            foreach (var beacon in await Client.ListBeaconsAsync()) ShowBeacon(beacon);
        }

        void Update()
        {
            var hit = pointer.FloorHit();
            _sampler.Tick(Time.timeAsDouble, hit);
            if (candidate != null)
            {
                candidate.gameObject.SetActive(Machine.Mode == Mode.Add && hit.HasValue);
                if (hit.HasValue) candidate.ShowCandidate(hit.Value, Quat.Identity);
            }
        }

        async void OnCommand(byte[] wav)
        {
            var request = Machine.RequestFor(_sampler.Stop(), pointer.BeaconUnderRay());
            if (request == null) return;
            try
            {
                var result = await Client.InteractAsync(request, wav, System.Guid.NewGuid().ToString());
                Machine.OnResult(result);
                foreach (var b in result.Beacons)
                {
                    if (result.Outcome == "deleted") HideBeacon(b.Id);
                    else if (result.Outcome == "created" || result.Outcome == "moved") ShowBeacon(b);
                }
                if (result.Outcome == "ignored") Debug.Log("MRPoS: " + result.Reason);
            }
            catch (ApiException e)
            {
                Debug.LogWarning("MRPoS: " + e.Message);  // e.g. fewer pointed spots than named places
            }
        }

        void ShowBeacon(Beacon b)
        {
            BeaconView view;
            if (!_beacons.TryGetValue(b.Id, out view)) _beacons[b.Id] = view = Instantiate(beaconPrefab, anchor.transform);
            view.Show(b);
        }

        void HideBeacon(string id)
        {
            BeaconView view;
            if (_beacons.TryGetValue(id, out view)) { Destroy(view.gameObject); _beacons.Remove(id); }
        }
    }
}
