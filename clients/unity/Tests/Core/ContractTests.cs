using System;
using System.Collections.Generic;
using System.IO;
using System.Linq;
using System.Runtime.Serialization;
using MRPoS.Core;
using NUnit.Framework;

namespace MRPoS.Core.Tests
{
    [DataContract]
    class Trace
    {
        [DataMember(Name = "pointer")] public List<PointerSample> Pointer;
        [DataMember(Name = "truth")] public List<TruthPose> Truth;
    }

    [DataContract]
    class TruthPose
    {
        [DataMember(Name = "x")] public double X;
        [DataMember(Name = "z")] public double Z;
        [DataMember(Name = "yaw_deg")] public double? YawDeg;
        [DataMember(Name = "label")] public string Label;
    }

    /// <summary>The C# client against a real `mrpos serve` on loopback: both sides agree on the wire.</summary>
    [TestFixture, Category("Contract")]
    public class ContractTests
    {
        MrposClient _client;

        [SetUp]
        public void Connect()
        {
            var url = Environment.GetEnvironmentVariable("MRPOS_CONTRACT_URL");
            var token = Environment.GetEnvironmentVariable("MRPOS_CONTRACT_TOKEN");
            if (string.IsNullOrEmpty(url) || string.IsNullOrEmpty(token))
                Assert.Ignore("set MRPOS_CONTRACT_URL and MRPOS_CONTRACT_TOKEN to a running mrpos serve (tests/clients does)");
            _client = new MrposClient(new HttpClientTransport(url), token);
        }

        static Trace ReadTrace(string id)
        {
            return Json.Read<Trace>(File.ReadAllText(Path.Combine(Speech.Dir, "pointer", id + ".json")));
        }

        [Test]
        public void LabelAddInteractionUndoAndGo()
        {
            var label = _client.CreateLabelAsync("contract desk", new Vec3(2.5, 0.7, -1.0), "desk").GetAwaiter().GetResult();
            Assert.AreEqual("contract desk", label.Name);
            Assert.IsTrue(_client.ListLabelsAsync().GetAwaiter().GetResult().Any(l => l.Id == label.Id));

            // Add: a real recording and its pointer trace, heard by the server's faster-whisper.
            var trace = ReadTrace("u01_enus");
            var wav = File.ReadAllBytes(Path.Combine(Speech.Dir, "u01_enus.wav"));
            var request = new InteractionRequest { Mode = "add", Pointer = trace.Pointer };
            var added = _client.InteractAsync(request, wav, Guid.NewGuid().ToString()).GetAwaiter().GetResult();
            Assert.AreEqual("created", added.Outcome, added.Reason);
            CollectionAssert.AreEqual(new[] { "tissue box" }, added.Labels);
            var beacon = added.Beacons.Single();
            Assert.That(beacon.Position.FloorDistanceTo(new Vec3(trace.Truth[0].X, 0, trace.Truth[0].Z)), Is.LessThan(0.05));
            Assert.That(beacon.Rotation.UnityYaw(), Is.EqualTo(trace.Truth[0].YawDeg.Value).Within(2.0));
            Assert.That(added.Timing.TotalS, Is.GreaterThan(0));

            // The beacon is there, with its version as ETag; a stale If-Match is refused.
            var got = _client.GetBeaconAsync(beacon.Id).GetAwaiter().GetResult();
            Assert.AreEqual("\"1\"", got.ETag);
            _client.MoveBeaconAsync(beacon.Id, new Vec3(0.1, 0, 0.2), Quat.Identity, got.ETag).GetAwaiter().GetResult();
            var stale = Assert.Throws<ApiException>(() =>
                _client.MoveBeaconAsync(beacon.Id, new Vec3(0.3, 0, 0.3), Quat.Identity, got.ETag).GetAwaiter().GetResult());
            Assert.AreEqual(412, stale.Status);
            Assert.AreEqual(412, stale.Problem.Status);
            StringAssert.Contains("version", stale.Problem.Detail);

            // Undo takes back the move, then the beacon.
            _client.UndoAsync().GetAwaiter().GetResult();
            Assert.That(_client.GetBeaconAsync(beacon.Id).GetAwaiter().GetResult().Value.Position.FloorDistanceTo(beacon.Position), Is.LessThan(1e-9));
            _client.UndoAsync().GetAwaiter().GetResult();
            Assert.IsFalse(_client.ListBeaconsAsync().GetAwaiter().GetResult().Any(b => b.Id == beacon.Id));
            var gone = Assert.Throws<ApiException>(() => _client.GetBeaconAsync(beacon.Id).GetAwaiter().GetResult());
            Assert.AreEqual(404, gone.Status);

            // Go: a beacon to send the robot to, and the navigation id that comes back.
            var again = _client.InteractAsync(request, wav).GetAwaiter().GetResult().Beacons.Single();
            var nav = _client.GoAsync(again.Id).GetAwaiter().GetResult();
            Assert.IsFalse(string.IsNullOrEmpty(nav.Id));
            Assert.AreEqual("requested", nav.Status);
            Assert.AreEqual(again.Id, _client.GetNavigationAsync(nav.Id).GetAwaiter().GetResult().BeaconId);
            Assert.IsTrue(_client.CancelNavigationAsync(nav.Id).GetAwaiter().GetResult().CancelRequested);
            Assert.IsNotNull(_client.ListRobotsAsync().GetAwaiter().GetResult());
        }

        [Test]
        public void FollowsTheEventStream()
        {
            var label = _client.CreateLabelAsync("stream probe " + Guid.NewGuid().ToString("N").Substring(0, 6), new Vec3(0, 0, 4)).GetAwaiter().GetResult();
            var seen = new List<ServerSentEvent>();
            using (var cancel = new System.Threading.CancellationTokenSource(TimeSpan.FromSeconds(20)))
            {
                var last = _client.FollowEventsAsync(0, e =>
                {
                    lock (seen) seen.Add(e);
                    if (e.Data.Contains(label.Id)) cancel.Cancel();
                }, cancel.Token).GetAwaiter().GetResult();
                Assert.IsFalse(string.IsNullOrEmpty(last));
            }
            var mine = seen.Single(e => e.Data.Contains(label.Id));
            Assert.AreEqual("LabelCreated", mine.Event);
            Assert.That(long.Parse(mine.Id), Is.GreaterThan(0));
        }

        [Test]
        public void TheServerNamesItsLogAndItsPingsKeepTheWatchdogQuiet()
        {
            var room = _client.ReadRoomAsync().GetAwaiter().GetResult();
            Assert.AreEqual(32, room.Log.Length);
            var page = _client.LogAsync(room.Seq).GetAwaiter().GetResult();
            Assert.AreEqual(room.Log, page.Log);
            Assert.That(page.Head, Is.GreaterThanOrEqualTo(room.Seq));
            var cursor = new EventCursor();
            cursor.StartAt(room.Seq, room.Log);
            Assert.IsFalse(cursor.OfAnotherLog(page.Log, page.Head));
            // the contract server pings every 0.5 s: a watchdog that barks after 1.5 s of silence stays quiet
            // for 4 s with no event at all, and the follow ends only when the caller stops it
            using (var stop = new System.Threading.CancellationTokenSource(TimeSpan.FromSeconds(4)))
            {
                var started = DateTime.UtcNow;
                _client.FollowEventsAsync(page.Head + 1000000, _ => { }, stop.Token, new StreamWatchdog(0.5, 0.5)).GetAwaiter().GetResult();
                Assert.That((DateTime.UtcNow - started).TotalSeconds, Is.GreaterThan(3.5));
            }
        }

        [Test]
        public void AHeldCommandIsSentAsHeld()
        {
            var trace = ReadTrace("u01_enus");
            var wav = File.ReadAllBytes(Path.Combine(Speech.Dir, "u01_enus.wav"));
            var request = new InteractionRequest { Mode = "add", Pointer = trace.Pointer, DryRun = true, Capture = Captures.Wire(Capture.Hold) };
            var heard = _client.InteractAsync(request, wav).GetAwaiter().GetResult();
            CollectionAssert.AreEqual(new[] { "tissue box" }, heard.Labels);
            // the field and its values are the server's: one it does not know is refused, naming the field
            request.Capture = "shouted";
            var refused = Assert.Throws<ApiException>(() => _client.InteractAsync(request, wav).GetAwaiter().GetResult());
            Assert.AreEqual(422, refused.Status);
            StringAssert.Contains("capture", refused.Message + " " + refused.Problem.Detail);
        }

        [Test]
        public void TheStreamFollowedFromTheRoomsSeqBringsOnlyWhatChangedSince()
        {
            _client.CreateLabelAsync("contract shelf before", new Vec3(1, 0.5, 1), "old shelf").GetAwaiter().GetResult();
            var room = _client.ReadRoomAsync().GetAwaiter().GetResult();
            Assert.IsTrue(room.Labels.Any(l => l.Name == "contract shelf before"));
            var cursor = new EventCursor();
            cursor.StartAt(room.Seq);
            var label = _client.CreateLabelAsync("contract shelf after", new Vec3(1, 0.5, 2), "new shelf").GetAwaiter().GetResult();
            var fresh = new List<ServerSentEvent>();
            using (var cancel = new System.Threading.CancellationTokenSource(TimeSpan.FromSeconds(20)))
            {
                _client.FollowEventsAsync(cursor.After, e =>
                {
                    lock (fresh) if (cursor.Saw(e.Id)) fresh.Add(e);
                    if (e.Data.Contains(label.Id)) cancel.Cancel();
                }, cancel.Token).GetAwaiter().GetResult();
            }
            Assert.AreEqual(1, fresh.Count, "the history the room already held is not replayed");
            Assert.AreEqual("LabelCreated", fresh[0].Event);
            Assert.AreEqual(room.Seq + 1, cursor.After);
        }

        [Test]
        public void GoModeInteractionAndProblems()
        {
            var trace = ReadTrace("u15_enus");
            var spot = trace.Pointer.Last();
            var add = new InteractionRequest { Mode = "add", Pointer = Enumerable.Range(0, 20).Select(i => new PointerSample(i * 0.1, new Vec3(spot.X, 0, spot.Z))).ToList() };
            var placed = _client.InteractAsync(add, File.ReadAllBytes(Path.Combine(Speech.Dir, "u01_enus.wav"))).GetAwaiter().GetResult();
            var beacon = placed.Beacons.Single();
            var go = new InteractionRequest { Mode = "go", Pointer = trace.Pointer };
            var result = _client.InteractAsync(go, File.ReadAllBytes(Path.Combine(Speech.Dir, "u15_enus.wav"))).GetAwaiter().GetResult();
            Assert.AreEqual("navigating", result.Outcome);
            Assert.AreEqual(beacon.Id, result.Navigation.BeaconId);

            var bad = new InteractionRequest { Mode = "add", Pointer = new List<PointerSample> { new PointerSample(1, new Vec3()), new PointerSample(0.5, new Vec3()) } };
            var problem = Assert.Throws<ApiException>(() => _client.InteractAsync(bad, File.ReadAllBytes(Path.Combine(Speech.Dir, "u01_enus.wav"))).GetAwaiter().GetResult());
            Assert.AreEqual(422, problem.Status);
            StringAssert.Contains("increase", problem.Problem.Detail);
        }

        [Test]
        public void TheStageButtonReadsItsTrialAndEndsIt()
        {
            // tests/clients/test_unity_core.py started P01's first trial on this token, letting them end it
            var trial = _client.CurrentTrialAsync().GetAwaiter().GetResult();
            Assert.IsNotNull(trial, "no trial runs on the contract token");
            Assert.AreEqual("P01", trial.Participant);
            Assert.AreEqual("mrpos", trial.Condition);
            Assert.AreEqual("Stage 1", trial.Stage);
            Assert.IsTrue(trial.Running && trial.ParticipantEnds);
            StringAssert.StartsWith("P01 \u00b7 mrpos \u00b7 Stage 1 \u00b7 ", Trial.Describe(trial, 3.0));
            var ended = _client.EndTrialAsync(trial.Id).GetAwaiter().GetResult();
            Assert.IsFalse(ended.Running);
            Assert.IsNull(_client.CurrentTrialAsync().GetAwaiter().GetResult());
        }

        MrposClient ManualHeadset()
        {
            var token = Environment.GetEnvironmentVariable("MRPOS_CONTRACT_MANUAL_TOKEN");
            if (string.IsNullOrEmpty(token)) Assert.Ignore("set MRPOS_CONTRACT_MANUAL_TOKEN to a headset running a manual trial (tests/clients does)");
            return new MrposClient(new HttpClientTransport(Environment.GetEnvironmentVariable("MRPOS_CONTRACT_URL")), token);
        }

        [Test]
        public void AManualTrialRefusesSpeechAndRecordsTheAirTappedBeacon()
        {
            // tests/clients/test_unity_core.py started P02's manual trial on this token
            var headset = ManualHeadset();
            var trial = headset.CurrentTrialAsync().GetAwaiter().GetResult();
            Assert.AreEqual("manual", trial.Condition);
            Assert.IsFalse(StudyCondition.SpokenCommandsOn(trial));
            var trace = ReadTrace("u01_enus");
            var spoken = new InteractionRequest { Mode = "add", Pointer = trace.Pointer };
            var refused = Assert.Throws<ApiException>(() =>
                headset.InteractAsync(spoken, File.ReadAllBytes(Path.Combine(Speech.Dir, "u01_enus.wav"))).GetAwaiter().GetResult());
            Assert.AreEqual(409, refused.Status);

            // the air tap, as the headset's gesture makes it: pinch at (0.5, 1.0), drag toward +x, let go 1.8 s later
            var hand = new HandPlacement();
            hand.Tick(100.0, true, new Vec3(0.5, 0, 1.0), null);
            Assert.AreEqual(Gesture.Placed, hand.Tick(101.8, false, new Vec3(1.5, 0, 1.0), null));
            var placed = hand.Last;
            var beacon = headset.PlaceBeaconAsync(placed.Position, placed.Rotation, placed.Seconds).GetAwaiter().GetResult();
            Assert.That(beacon.Rotation.UnityYaw(), Is.EqualTo(90).Within(1e-6));
            var moved = headset.MoveBeaconAsync(beacon.Id, new Vec3(0.7, 0, 1.2), beacon.Rotation, placedInS: 2.2).GetAwaiter().GetResult();
            Assert.AreEqual(2, moved.Version);
            var after = headset.CurrentTrialAsync().GetAwaiter().GetResult();
            Assert.AreEqual(1, after.Metrics.Adds, "the same Add the web's manual placement records");
            Assert.AreEqual(1, after.Metrics.Edits);
        }

        [Test]
        public void TheVoiceCalibrationIsHeardAndFinished()
        {
            var headset = ManualHeadset();
            var shown = headset.CurrentPromptAsync().GetAwaiter().GetResult();
            Assert.IsNotNull(shown, "the experimenter sent the calibration to this device");
            Assert.AreEqual("calibration", shown.Prompt.Step);
            Assert.That(shown.Calibration.Count, Is.GreaterThan(1));
            StringAssert.StartsWith("Make an object here facing", shown.Calibration[0]);
            var round = new CalibrationRound(shown.Calibration);
            var heard = headset.SttAsync(File.ReadAllBytes(Path.Combine(Speech.Dir, "u01_enus.wav"))).GetAwaiter().GetResult();
            StringAssert.Contains("tissue", heard.Text.ToLowerInvariant());
            round.Heard(heard.Text);
            Assert.AreEqual(1, round.Index);
            var done = headset.PromptDoneAsync(shown.Prompt.Seq).GetAwaiter().GetResult();
            Assert.IsTrue(done.Done);
            Assert.IsNull(headset.CurrentPromptAsync().GetAwaiter().GetResult());
        }
    }
}
