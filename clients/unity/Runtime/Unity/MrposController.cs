using System;
using System.Collections.Generic;
using System.Threading;
using System.Threading.Tasks;
using MRPoS.Core;
using UnityEngine;

namespace MRPoS.Unity
{
    /// <summary>
    /// Glue: voice onset starts the pointer sampler, the finished command goes to POST /v1/interactions in the
    /// hand menu's mode (one at a time), the answer and the event stream update what is shown. The logic lives
    /// in MRPoS.Core; failures are shown on the status panel and retried, never thrown into Unity. Nothing is
    /// listened for or sent until the image target is tracked (TrackingGate): before that the frame is the
    /// head's start frame.
    /// </summary>
    public class MrposController : MonoBehaviour
    {
        public MrposSettings settings;
        public ImageTargetAnchor anchor;
        public MicrophoneCapture microphone;
        public FloorPointer pointer;
        public BeaconView beaconPrefab;
        public LabelView labelPrefab;
        public BeaconView candidate;  // the semi-transparent preview in Add and Edit
        public StatusPanel statusPanel;
        public float retrySeconds = 3f;

        public MrposClient Client { get; private set; }
        public InteractionStateMachine Machine { get; private set; }
        readonly PointerSampler _sampler = new PointerSampler();
        readonly Dictionary<string, BeaconView> _beacons = new Dictionary<string, BeaconView>();
        readonly Dictionary<string, LabelView> _labels = new Dictionary<string, LabelView>();
        readonly EventCursor _cursor = new EventCursor();
        readonly ReloadCoalescer _reloads = new ReloadCoalescer();
        TrackingGate _gate;
        string _gateReason;
        readonly HandPlacement _hand = new HandPlacement();
        ShownPrompt _prompt;  // the experimenter's step on this device, or null
        CalibrationRound _calibration;
        public float studyPollSeconds = 2f;
        SynchronizationContext _main;
        CancellationTokenSource _stop;

        void Awake()
        {
            _main = SynchronizationContext.Current;
            Machine = new InteractionStateMachine();
            Client = new MrposClient(new UnityWebRequestTransport(settings.backendUrl), settings.token);
            _gate = new TrackingGate(settings.markerWidthMetres);
            microphone.VoiceStarted += () => { if (Machine.Listening && _gate.Ready) _sampler.Start(Time.timeAsDouble); };
            microphone.CommandFinished += (wav, voiced, capture) => { var _ = OnCommand(wav, voiced, capture); };
            microphone.Status += Show;
        }

        // Start, not Awake: every object's Awake has run by now (the status panel's among them), and Unity
        // orders Awake across objects in no particular way.
        void Start()
        {
            _stop = new CancellationTokenSource();
            var _ = ConnectLoop(_stop.Token);
            var __ = StudyLoop(_stop.Token);
        }

        /// <summary>
        /// The study, read every few seconds: a manual trial turns the spoken modes off and the air-tap
        /// placement on (the server refuses speech in it too); a step the experimenter sent this device shows
        /// on the panel. A headset with no study sees nothing of this.
        /// </summary>
        async Task StudyLoop(CancellationToken stop)
        {
            while (!stop.IsCancellationRequested)
            {
                try
                {
                    var trial = await Client.CurrentTrialAsync();
                    bool manual = !StudyCondition.SpokenCommandsOn(trial);
                    if (manual != Machine.Manual)
                    {
                        Machine.SetManual(manual);
                        _hand.Cancel();
                        Show(manual ? StudyCondition.ManualHint : "the manual trial ended: spoken commands are on again");
                    }
                    var shown = await Client.CurrentPromptAsync();
                    if ((shown == null ? -1 : shown.Prompt.Seq) != (_prompt == null ? -1 : _prompt.Prompt.Seq))
                    {
                        _prompt = shown;
                        _calibration = shown != null && shown.Prompt.Step == "calibration" ? new CalibrationRound(shown.Calibration) : null;
                        var line = PromptPanel.Describe(shown);
                        if (line != null) Show(_calibration != null ? line + "\n" + _calibration.Describe() : line);
                    }
                }
                catch (Exception)
                {
                    // the connection loop says what is wrong with the server; the study is read again next time
                }
                await Task.Delay(TimeSpan.FromSeconds(studyPollSeconds));
            }
        }

        void OnDestroy() { if (_stop != null) _stop.Cancel(); }

        /// <summary>
        /// Read the room once, then follow the event stream from the event it was read at; a reconnect resumes
        /// after the last event seen (what changed meanwhile comes down the stream), so no history is replayed,
        /// unless the server now holds another log (a database made anew): then the room is read again. A
        /// stream that goes silent past the server's pings is dropped and followed again. On any failure say
        /// why and try again.
        /// </summary>
        async Task ConnectLoop(CancellationToken stop)
        {
            while (!stop.IsCancellationRequested)
            {
                try
                {
                    Show("connecting to " + settings.backendUrl);
                    if (_cursor.Started)
                    {
                        var page = await Client.LogAsync(_cursor.After);
                        if (_cursor.OfAnotherLog(page.Log, page.Head))
                        {
                            Show("the server holds another event log now: reading the room again");
                            _cursor.Forget();
                        }
                    }
                    if (!_cursor.Started)
                    {
                        var room = await Client.ReadRoomAsync();
                        ShowRoom(room);
                        _cursor.StartAt(room.Seq, room.Log);
                    }
                    Show("connected: " + Machine.Mode);
                    var watchdog = new StreamWatchdog(settings.streamPingSeconds);
                    await Client.FollowEventsAsync(_cursor.After, e => _main.Post(_ => OnEvent(e), null), stop, watchdog);
                }
                catch (ApiException e)
                {
                    Show(e.IsConnectionError ? e.Message : "the server refused: " + e.Message);
                }
                catch (Exception e) when (!(e is OperationCanceledException))
                {
                    Show("error: " + e.Message);
                }
                if (!stop.IsCancellationRequested) await Task.Delay(TimeSpan.FromSeconds(retrySeconds));
            }
        }

        void OnEvent(ServerSentEvent e)
        {
            if (!_cursor.Saw(e.Id)) return;  // already in what was read
            // Another headset, the web page or curl changed something: read the room again, once per burst.
            if (e.Event.StartsWith("Beacon") || e.Event.StartsWith("Label")) RequestReload();
        }

        void RequestReload()
        {
            if (_reloads.Request()) { var _ = Reload(); }
        }

        async Task Reload()
        {
            do
            {
                try { ShowRoom(await Client.ReadRoomAsync()); }
                catch (Exception e) { Show("reload failed: " + e.Message); }
            } while (_reloads.Finished());
        }

        void ShowRoom(Room room)
        {
            var beacons = new HashSet<string>();
            foreach (var b in room.Beacons) { ShowBeacon(b); beacons.Add(b.Id); }
            foreach (var id in new List<string>(_beacons.Keys)) if (!beacons.Contains(id)) HideBeacon(id);
            var labels = new HashSet<string>();
            foreach (var l in room.Labels) { ShowLabel(l); labels.Add(l.Id); }
            foreach (var id in new List<string>(_labels.Keys)) if (!labels.Contains(id)) HideLabel(id);
        }

        void Update()
        {
            _gate.Update(anchor.Tracking, anchor.FrameScale, anchor.TargetWidthMetres);
            if (_gate.Reason != _gateReason)
            {
                _gateReason = _gate.Reason;
                Show(_gateReason ?? "the marker is tracked: " + Machine.Mode);
            }
            var hit = _gate.Ready ? pointer.FloorHit() : null;
            _sampler.Tick(Time.timeAsDouble, hit, pointer.BeaconUnderRay());
            if (Machine.Mode == Mode.Place && _gate.Ready) Manual(hit);
            if (candidate != null)
            {
                // the manual gesture's preview faces where the ray is dragged; the spoken modes' faces nothing yet
                var byHand = Machine.Mode == Mode.Place && hit.HasValue ? _hand.Preview(hit.Value) : null;
                bool preview = byHand != null || (Machine.Mode == Mode.Add || Machine.Mode == Mode.EditPlace) && hit.HasValue;
                candidate.gameObject.SetActive(preview);
                if (byHand != null) candidate.ShowCandidate(byHand.Position, byHand.Rotation);
                else if (preview) candidate.ShowCandidate(hit.Value, Quat.Identity);
            }
        }

        /// <summary>MRNaB's air tap, a frame of it: pinch on the floor, drag toward the facing, let go.</summary>
        void Manual(Vec3? hit)
        {
            switch (_hand.Tick(Time.timeAsDouble, pointer.Pinched, hit, pointer.BeaconUnderRay()))
            {
                case Gesture.Taken: Show("beacon taken: air-tap where it should stand now"); break;
                case Gesture.AwaitingHeading: Show("now air-tap where it should face"); break;
                case Gesture.Placed: var _ = SendPlaced(_hand.Last); break;
            }
        }

        async Task SendPlaced(HandPlaced placed)
        {
            try
            {
                var b = placed.BeaconId != null
                    ? await Client.MoveBeaconAsync(placed.BeaconId, placed.Position, placed.Rotation, placedInS: placed.Seconds)
                    : await Client.PlaceBeaconAsync(placed.Position, placed.Rotation, placed.Seconds);
                ShowBeacon(b);
                Show((placed.BeaconId != null ? "moved" : "placed") + " a beacon facing " + b.Rotation.UnityYaw().ToString("0") + "\u00b0");
            }
            catch (Exception e) { Show(e.Message); }
        }

        /// <summary>A sentence said for the voice calibration: only heard (POST /v1/stt), nothing placed.</summary>
        async Task Calibrate(byte[] wav)
        {
            try
            {
                var heard = await Client.SttAsync(wav);
                _calibration.Heard(heard.Text);
                Show(_calibration.Describe());
                if (_calibration.Finished && _prompt != null) await Client.PromptDoneAsync(_prompt.Prompt.Seq);
            }
            catch (Exception e) { Show(e.Message); }
        }

        async Task OnCommand(byte[] wav, double voicedSeconds, Capture capture)
        {
            if (_calibration != null && !_calibration.Finished)  // heard in any mode, as the web page's calibration is
            {
                if (_sampler.Active) _sampler.Stop(voicedSeconds);
                await Calibrate(wav);
                return;
            }
            if (!_sampler.Active) return;
            var samples = _sampler.Stop(voicedSeconds);  // the closing silence is not pointing
            if (!_gate.Ready)
            {
                Show("not sent: " + _gate.Reason);  // the marker was lost while the command was spoken
                return;
            }
            var request = Machine.RequestFor(samples, _sampler.BeaconAtEnd);
            if (request == null) return;
            request.Capture = Captures.Wire(capture);  // held Talk: addressed to the system
            Machine.Sent();
            Show("…");
            try
            {
                var result = await Client.InteractAsync(request, wav, Guid.NewGuid().ToString());
                Machine.OnResult(result);
                foreach (var b in result.Beacons)
                {
                    if (result.Outcome == "deleted") HideBeacon(b.Id);
                    else if (result.Outcome == "created" || result.Outcome == "moved") ShowBeacon(b);
                }
                Show("heard \"" + result.Transcript + "\": " + result.Outcome + (result.Reason != null ? " — " + result.Reason : ""));
            }
            catch (ApiException e)
            {
                Machine.OnFailed();
                Show(e.Message);  // e.g. fewer pointed spots than named places
            }
            catch (Exception e)
            {
                Machine.OnFailed();
                Show("error: " + e.Message);
            }
        }

        /// <summary>The hand menu's Undo: takes back this headset's latest change still in effect.</summary>
        public async void Undo()
        {
            if (Machine.Busy) return;
            try
            {
                var r = await Client.UndoAsync();
                Show(r.Undone.Count == 0 ? "nothing to undo" : "undone");
                RequestReload();
            }
            catch (Exception e) { Show(e.Message); }
        }

        Trial _stageShown;  // what the last Stage press showed
        float _stageShownAt;
        const float StageConfirmSeconds = 5f;  // a second press this soon says "done", where the experimenter allows it

        /// <summary>
        /// The hand menu's Stage (the paper's experimental control): shows the trial running on this headset,
        /// its time and counts; pressed again within a few seconds it ends the trial, if the experimenter
        /// started it letting the participant say they are done.
        /// </summary>
        public async void Stage()
        {
            try
            {
                if (_prompt != null && _prompt.Prompt.Step == "instructions")
                {
                    await Client.PromptDoneAsync(_prompt.Prompt.Seq);  // the participant read the trial's instructions
                    _prompt = null;
                    Show("ready: the experimenter starts the trial");
                    return;
                }
                if (_stageShown != null && _stageShown.ParticipantEnds && Time.time - _stageShownAt < StageConfirmSeconds)
                {
                    var ended = await Client.EndTrialAsync(_stageShown.Id);
                    _stageShown = null;
                    Show(ended.Stage + " done in " + ended.Metrics.DurationS.ToString("0.0", System.Globalization.CultureInfo.InvariantCulture) + " s");
                    return;
                }
                var t = await Client.CurrentTrialAsync();
                _stageShown = t;
                _stageShownAt = Time.time;
                var line = Trial.Describe(t, t == null ? 0 : t.SecondsSince(DateTime.UtcNow));
                Show(t != null && t.ParticipantEnds ? line + "\npress Stage again to say you are done" : line);
            }
            catch (Exception e)
            {
                _stageShown = null;
                Show(e.Message);
            }
        }

        public void Show(string text)
        {
            if (statusPanel != null) statusPanel.Show("MRPoS · " + Machine.Mode + (Machine.Busy ? " (busy)" : "") + "\n" + text);
        }

        void ShowLabel(Label label)
        {
            LabelView view;
            if (!_labels.TryGetValue(label.Id, out view)) _labels[label.Id] = view = Instantiate(labelPrefab, anchor.transform);
            view.Show(label);
        }

        void ShowBeacon(Beacon b)
        {
            BeaconView view;
            if (!_beacons.TryGetValue(b.Id, out view)) _beacons[b.Id] = view = Instantiate(beaconPrefab, anchor.transform);
            view.Show(b);
        }

        void HideLabel(string id)
        {
            LabelView view;
            if (_labels.TryGetValue(id, out view)) { Destroy(view.gameObject); _labels.Remove(id); }
        }

        void HideBeacon(string id)
        {
            BeaconView view;
            if (_beacons.TryGetValue(id, out view)) { Destroy(view.gameObject); _beacons.Remove(id); }
        }
    }
}
