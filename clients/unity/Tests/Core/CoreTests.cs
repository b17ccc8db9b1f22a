using System;
using System.Collections.Generic;
using System.IO;
using System.Linq;
using MRPoS.Core;
using NUnit.Framework;

namespace MRPoS.Core.Tests
{
    static class Speech
    {
        /// <summary>../shared/speech beside the repository, or MRPOS_SPEECH_DIR.</summary>
        public static string Dir
        {
            get
            {
                var env = Environment.GetEnvironmentVariable("MRPOS_SPEECH_DIR");
                if (!string.IsNullOrEmpty(env)) return env;
                var here = AppDomain.CurrentDomain.BaseDirectory;
                return Path.GetFullPath(Path.Combine(here, "..", "..", "..", "..", "shared", "speech"));
            }
        }
    }

    [TestFixture]
    public class StageTests
    {
        [Test]
        public void TheStageLineNamesTheTrialOrSaysNoneRuns()
        {
            Assert.AreEqual("no trial running on this headset", Trial.Describe(null, 0));
            var json = "{\"id\":\"t1\",\"participant\":\"P03\",\"condition\":\"manual\",\"stage\":\"Stage 2\"," +
                       "\"participant_ends\":false,\"running\":true,\"started_at\":\"2026-12-18T10:00:00Z\"," +
                       "\"metrics\":{\"duration_s\":12.4,\"adds\":2,\"edits\":1,\"ignored\":0,\"missing\":1,\"extra\":0}}";
            var t = Json.Read<Trial>(json);
            Assert.AreEqual("P03 \u00b7 manual \u00b7 Stage 2 \u00b7 13 s \u00b7 2 add, 1 edit", Trial.Describe(t, 12.5));
            Assert.IsFalse(t.ParticipantEnds);
            Assert.AreEqual(1, t.Metrics.Missing);
            Assert.AreEqual(90.0, t.SecondsSince(new DateTime(2026, 12, 18, 10, 1, 30, DateTimeKind.Utc)), 1e-6);
        }
    }

    [TestFixture]
    public class WavTests
    {
        [Test]
        public void EncodedWavReadsBackAs16kMonoPcm16()
        {
            var x = Enumerable.Range(0, 1600).Select(i => (float)(0.5 * Math.Sin(i * 0.1))).ToArray();
            var wav = Wav.Encode(x, 16000);
            Assert.AreEqual(44 + 3200, wav.Length);
            int rate;
            var back = Wav.Decode(wav, out rate);
            Assert.AreEqual(16000, rate);
            Assert.AreEqual(x.Length, back.Length);
            for (int i = 0; i < x.Length; i++) Assert.That(back[i], Is.EqualTo(x[i]).Within(1.0 / 32767 + 1e-6));
        }

        [Test]
        public void MicrophoneRatesAreResampledTo16k()
        {
            var one_second = new float[48000];
            int rate;
            Assert.AreEqual(16000, Wav.Decode(Wav.Encode(one_second, 48000), out rate).Length);
            Assert.AreEqual(16000, Wav.Decode(Wav.Encode(new float[44100], 44100), out rate).Length);
        }

        [Test]
        public void ReadsTheSharedRecordings()
        {
            int rate;
            var samples = Wav.Decode(File.ReadAllBytes(Path.Combine(Speech.Dir, "u01_enus.wav")), out rate);
            Assert.AreEqual(16000, rate);
            Assert.That(samples.Length / 16000.0, Is.EqualTo(3.733).Within(0.01));
        }

        [Test]
        public void RefusesWhatIsNotAWav()
        {
            int rate;
            Assert.Throws<FormatException>(() => Wav.Decode(new byte[] { 0x49, 0x44, 0x33, 0x03, 0, 0, 0, 0, 0, 0, 0, 0 }, out rate));
        }
    }

    [TestFixture]
    public class VoiceActivityDetectorTests
    {
        static float[] Tone(double seconds, double amplitude, int rate = 16000)
        {
            return Enumerable.Range(0, (int)(seconds * rate)).Select(i => (float)(amplitude * Math.Sin(2 * Math.PI * 220 * i / rate))).ToArray();
        }

        static List<Tuple<double, VadEvent>> Run(VoiceActivityDetector vad, float[] audio, int chunk = 320)
        {
            var events = new List<Tuple<double, VadEvent>>();
            for (int i = 0; i < audio.Length; i += chunk)
            {
                var part = audio.Skip(i).Take(chunk).ToArray();
                foreach (var e in vad.Feed(part)) events.Add(Tuple.Create((i + part.Length) / 16000.0, e));
            }
            return events;
        }

        [Test]
        public void OnsetThenSilenceEndsTheCommand()
        {
            var vad = new VoiceActivityDetector(16000);
            var audio = Tone(0.5, 0.001).Concat(Tone(1.0, 0.3)).Concat(Tone(1.0, 0.001)).ToArray();
            var events = Run(vad, audio);
            Assert.AreEqual(2, events.Count);
            Assert.AreEqual(VadEvent.VoiceStarted, events[0].Item2);
            Assert.That(events[0].Item1, Is.EqualTo(0.56).Within(0.03));
            Assert.AreEqual(VadEvent.VoiceEnded, events[1].Item2);
            Assert.That(events[1].Item1, Is.EqualTo(1.5 + vad.SilenceSeconds).Within(0.03));
            var command = vad.TakeCommand();
            Assert.That(command.Length / 16000.0, Is.GreaterThan(1.0 + vad.SilenceSeconds));  // pre-roll kept
        }

        [Test]
        public void HysteresisKeepsAQuietPassageInsideTheCommand()
        {
            var vad = new VoiceActivityDetector(16000);
            // 0.015 RMS-ish: below the onset threshold but above its release level, for longer than the silence
            var audio = Tone(0.3, 0.3).Concat(Tone(1.0, 0.02)).Concat(Tone(0.3, 0.3)).Concat(Tone(1.0, 0)).ToArray();
            var events = Run(vad, audio);
            Assert.AreEqual(new[] { VadEvent.VoiceStarted, VadEvent.VoiceEnded }, events.Select(e => e.Item2).ToArray());
            Assert.That(events[1].Item1, Is.GreaterThan(1.6));
        }

        [Test]
        public void AHeldTalkSpansItsPausesAndEndsOnlyAtTheRelease()
        {
            var vad = new VoiceActivityDetector(16000);
            Run(vad, Tone(0.5, 0.001));
            Assert.AreEqual(VadEvent.VoiceStarted, vad.Hold());  // at the press, before any voice
            Assert.IsTrue(vad.Held && vad.Speaking);
            // a word, a pause far longer than the silence that ends a listened command, another word
            var events = Run(vad, Tone(0.6, 0.3).Concat(Tone(1.5, 0.001)).Concat(Tone(0.6, 0.3)).Concat(Tone(0.4, 0.001)).ToArray());
            Assert.AreEqual(0, events.Count);
            Assert.AreEqual(VadEvent.VoiceEnded, vad.Release());
            Assert.AreEqual(Capture.Hold, vad.LastCapture);
            Assert.IsFalse(vad.LastWasCut || vad.Held);
            Assert.That(vad.LastVoicedSeconds, Is.EqualTo(2.7).Within(0.05));  // the quiet before the release is not speech
            Assert.That(vad.TakeCommand().Length / 16000.0, Is.EqualTo(vad.PreRollSeconds + vad.OnsetSeconds + 3.1).Within(0.03));  // pre-roll, the whole hold
            Assert.AreEqual("hold", Captures.Wire(vad.LastCapture));
            Assert.AreEqual(VadEvent.None, vad.Release());  // a second release ends nothing
        }

        [Test]
        public void TalkHeldDuringAListenedCommandMakesItHeldAndAListenedOneStaysListening()
        {
            var vad = new VoiceActivityDetector(16000);
            var started = Run(vad, Tone(0.3, 0.3));
            Assert.AreEqual(VadEvent.VoiceStarted, started.Single().Item2);
            Assert.AreEqual(VadEvent.None, vad.Hold());  // already a command: it becomes the held one
            Run(vad, Tone(1.0, 0.001));
            Assert.AreEqual(VadEvent.VoiceEnded, vad.Release());
            Assert.AreEqual(Capture.Hold, vad.LastCapture);
            var listened = Run(vad, Tone(0.5, 0.3).Concat(Tone(1.0, 0.001)).ToArray());
            Assert.AreEqual(VadEvent.VoiceEnded, listened.Last().Item2);
            Assert.AreEqual(Capture.Listening, vad.LastCapture);
            Assert.AreEqual("listening", Captures.Wire(vad.LastCapture));
        }

        [Test]
        public void AHandThatNeverLetsGoIsCutAtTheHeldMaximum()
        {
            var vad = new VoiceActivityDetector(16000) { MaxHeldSeconds = 5 };
            vad.Hold();
            var events = Run(vad, Tone(7, 0.001));
            Assert.AreEqual(VadEvent.VoiceEnded, events.Single().Item2);
            Assert.That(events[0].Item1, Is.EqualTo(5.0).Within(0.05));
            Assert.IsTrue(vad.LastWasCut);
            Assert.AreEqual(Capture.Hold, vad.LastCapture);
            Assert.AreEqual(VadEvent.None, vad.Release());
        }

        [Test]
        public void ShortClicksDoNotStartACommand()
        {
            var vad = new VoiceActivityDetector(16000);
            var audio = Tone(0.02, 0.5).Concat(Tone(0.5, 0)).Concat(Tone(0.02, 0.5)).Concat(Tone(0.5, 0)).ToArray();
            Assert.AreEqual(0, Run(vad, audio).Count);
        }

        [Test]
        public void CalibrationSetsTheThresholdFromRoomNoise()
        {
            var vad = new VoiceActivityDetector(16000);
            var noise = Tone(1.0, 0.02);  // RMS 0.0141
            Assert.That(vad.Calibrate(noise), Is.EqualTo(0.02 / Math.Sqrt(2) * 3).Within(1e-3));
            Assert.AreEqual(0.005, vad.Calibrate(new float[1600]));  // a silent room still gets a floor
        }

        [Test]
        public void SteadyNoiseNeverKeepsACommandOpenPastItsMaximum()
        {
            var vad = new VoiceActivityDetector(16000) { MaxCommandSeconds = 8 };
            var events = Run(vad, Tone(30, 0.3));
            Assert.That(events.Count(e => e.Item2 == VadEvent.VoiceEnded), Is.GreaterThanOrEqualTo(3));
            Assert.That(events.First(e => e.Item2 == VadEvent.VoiceEnded).Item1, Is.EqualTo(8.06).Within(0.05));
            Assert.IsTrue(vad.LastWasCut);
        }

        [Test]
        public void EveryEventOfAChunkIsReported()
        {
            var vad = new VoiceActivityDetector(16000);
            var two = Tone(0.3, 0.001).Concat(Tone(0.5, 0.3)).Concat(Tone(1.0, 0.001)).Concat(Tone(0.5, 0.3)).Concat(Tone(1.0, 0.001)).ToArray();
            Assert.AreEqual(new[] { VadEvent.VoiceStarted, VadEvent.VoiceEnded, VadEvent.VoiceStarted, VadEvent.VoiceEnded },
                            vad.Feed(two).ToArray());  // one chunk, four events
        }

        [Test]
        public void VoicedSecondsLeaveOutTheClosingSilence()
        {
            var vad = new VoiceActivityDetector(16000);
            Run(vad, Tone(0.5, 0.001).Concat(Tone(1.2, 0.3)).Concat(Tone(1.0, 0.001)).ToArray());
            Assert.That(vad.LastVoicedSeconds, Is.EqualTo(1.2).Within(0.08));
            Assert.IsFalse(vad.LastWasCut);
        }

        [Test]
        public void EverySharedRecordingIsOneCommand([Values("u01_enus", "u02_mbus1", "u08_mbus2", "u15_enus", "u16_mbus1", "u18_enus")] string id)
        {
            int rate;
            var audio = Wav.Decode(File.ReadAllBytes(Path.Combine(Speech.Dir, id + ".wav")), out rate);
            var vad = new VoiceActivityDetector(rate) { SilenceSeconds = 0.35 };
            var padded = audio.Concat(new float[rate]).ToArray();  // the room stays quiet after the command
            var events = Run(vad, padded);
            Assert.AreEqual(2, events.Count, id);  // one command: no split in the middle of the speech
            Assert.AreEqual(VadEvent.VoiceStarted, events.First().Item2, id);
            Assert.That(events.First().Item1, Is.InRange(0.3, 0.6), id);  // 0.3 s of silence precedes the speech
            Assert.AreEqual(VadEvent.VoiceEnded, events.Last().Item2, id);
            // speech stops 0.4 s before the file ends; a quiet last phoneme may end it a little sooner
            double end = audio.Length / (double)rate;
            Assert.That(events.Last().Item1, Is.InRange(end - 0.5, end + 0.5), id);
        }
    }

    [TestFixture]
    public class PointerSamplerTests
    {
        [Test]
        public void SamplesEveryTenthOfASecondWhileVoiceIsActive()
        {
            var s = new PointerSampler();
            s.Start(100.0);
            for (int frame = 0; frame <= 60; frame++) s.Tick(100.0 + frame / 60.0, new Vec3(frame, 0, 0));
            var samples = s.Stop();
            Assert.AreEqual(11, samples.Count);
            for (int i = 0; i < samples.Count; i++) Assert.That(samples[i].T, Is.EqualTo(0.1 * i).Within(1.0 / 60 + 1e-9));
            Assert.That(samples.Zip(samples.Skip(1), (a, b) => b.T > a.T).All(x => x));
            s.Tick(102.0, new Vec3(0, 0, 0));  // after Stop nothing is recorded
            Assert.AreEqual(11, samples.Count);
        }

        [Test]
        public void SlowFramesAndMissedHitsDoNotShiftTheSchedule()
        {
            var s = new PointerSampler();
            s.Start(0);
            s.Tick(0.0, new Vec3(0, 0, 0));
            s.Tick(0.35, new Vec3(1, 0, 0));  // a long frame: one sample, schedule catches up
            s.Tick(0.41, null);  // pointer off the floor: no sample
            s.Tick(0.5, new Vec3(2, 0, 0));
            var samples = s.Stop();
            Assert.AreEqual(new[] { 0.0, 0.35, 0.5 }, samples.Select(x => Math.Round(x.T, 2)).ToArray());
        }
    }

    [TestFixture]
    public class SamplerEndAndMicrophoneTests
    {
        [Test]
        public void SamplesOfTheClosingSilenceAreDroppedAndTheBeaconIsReadAtTheEndOfSpeech()
        {
            var s = new PointerSampler();
            s.Start(0);
            for (int i = 0; i <= 20; i++)
                s.Tick(i * 0.1, new Vec3(i, 0, 0), i <= 12 ? "b-spoken-at" : "b-drifted-to");
            var kept = s.Stop(voicedSeconds: 1.2);
            Assert.AreEqual(13, kept.Count);  // 0.0 .. 1.2 s; the 0.8 s after it were silence
            Assert.AreEqual("b-spoken-at", s.BeaconAtEnd);
        }

        [Test]
        public void TheLoopingClipsUnreadSamplesWrap()
        {
            Assert.AreEqual(100, MicRing.Unread(300, 200, 160000));
            Assert.AreEqual(150, MicRing.Unread(50, 159900, 160000));  // the clip wrapped
            Assert.AreEqual(0, MicRing.Unread(7, 7, 160000));
            Assert.AreEqual(0, MicRing.Unread(7, 3, 0));  // no clip (no microphone)
        }

        [Test]
        public void CalibrationMeasuresTheTwoSecondsAfterThePress()
        {
            var vad = new VoiceActivityDetector(16000);
            var cal = new NoiseCalibration(vad, 16000, 2.0);
            Assert.IsFalse(cal.Feed(Enumerable.Repeat(0.01f, 16000).ToArray()));
            Assert.IsTrue(cal.Feed(Enumerable.Repeat(0.01f, 16000).Concat(Enumerable.Repeat(0.9f, 8000)).ToArray()));
            Assert.That(cal.Threshold, Is.EqualTo(0.03).Within(1e-6));  // the loud tail after 2 s is not the room
            Assert.That(vad.Threshold, Is.EqualTo(0.03).Within(1e-6));
        }
    }

    [TestFixture]
    public class ClientErrorTests
    {
        sealed class Canned : ITransport
        {
            readonly TransportResponse _r;
            public Canned(int status, string body) { _r = new TransportResponse { Status = status, Body = body }; }
            public System.Threading.Tasks.Task<TransportResponse> SendAsync(TransportRequest request)
            {
                return System.Threading.Tasks.Task.FromResult(_r);
            }
        }

        [Test]
        public void NoAnswerAtAllIsAConnectionErrorThatSaysWhatToCheck()
        {
            var client = new MrposClient(new Canned(0, "Cannot connect to destination host"), "t");
            var e = Assert.Throws<ApiException>(() => client.ListLabelsAsync().GetAwaiter().GetResult());
            Assert.IsTrue(e.IsConnectionError);
            StringAssert.Contains("cannot be reached", e.Message);
            StringAssert.Contains("HTTPS", e.Message);
        }

        [Test]
        public void AnAnswerThatIsNotTheExpectedJsonIsAnApiException()
        {
            var client = new MrposClient(new Canned(200, "<html>captive portal</html>"), "t");
            var e = Assert.Throws<ApiException>(() => client.ListBeaconsAsync().GetAwaiter().GetResult());
            Assert.IsFalse(e.IsConnectionError);
            StringAssert.Contains("not the JSON expected", e.Message);
        }
    }

    [TestFixture]
    public class InteractionStateMachineTests
    {
        [Test]
        public void OneCommandAtATime()
        {
            var m = new InteractionStateMachine();
            m.Press(MenuButton.Add);
            Assert.IsTrue(m.Listening);
            m.Sent();
            Assert.IsFalse(m.Listening);
            Assert.IsNull(m.RequestFor(P, null));  // no second command while one is in flight
            m.Press(MenuButton.Go);
            Assert.AreEqual(Mode.Add, m.Mode);  // the menu waits too
            m.OnFailed();
            Assert.IsTrue(m.Listening);
            m.Sent();
            m.OnResult(new InteractionResult { Outcome = "created", Beacons = new List<Beacon>() });
            Assert.IsTrue(m.Listening);
        }

        static readonly List<PointerSample> P = new List<PointerSample> { new PointerSample(0, new Vec3(1, 0, 1)) };

        [Test]
        public void EachModeSendsItsRequest()
        {
            var m = new InteractionStateMachine();
            Assert.IsFalse(m.Listening);
            Assert.IsNull(m.RequestFor(P, "b1"));  // Off: talk never becomes a request
            m.Press(MenuButton.Add);
            var add = m.RequestFor(P, "b1");
            Assert.AreEqual("add", add.Mode);
            Assert.IsNull(add.BeaconId);
            Assert.AreSame(P, add.Pointer);
            m.Press(MenuButton.Go);
            Assert.AreEqual("go", m.RequestFor(P, "b1").Mode);
            Assert.AreEqual("b1", m.RequestFor(P, "b1").BeaconId);
            m.Press(MenuButton.Delete);
            Assert.AreEqual("delete", m.RequestFor(P, null).Mode);
            m.Press(MenuButton.Off);
            Assert.IsNull(m.RequestFor(P, "b1"));
        }

        [Test]
        public void EditIsTakeThenPlace()
        {
            var m = new InteractionStateMachine();
            m.Press(MenuButton.Edit);
            Assert.AreEqual(Mode.EditTake, m.Mode);
            Assert.AreEqual("take", m.RequestFor(P, "b7").Mode);
            m.OnResult(new InteractionResult { Outcome = "ignored" });
            Assert.AreEqual(Mode.EditTake, m.Mode);  // nothing heard: still taking
            m.OnResult(new InteractionResult { Outcome = "selected", Beacons = new List<Beacon> { new Beacon { Id = "b7" } } });
            Assert.AreEqual(Mode.EditPlace, m.Mode);
            var edit = m.RequestFor(P, "other");
            Assert.AreEqual("edit", edit.Mode);
            Assert.AreEqual("b7", edit.BeaconId);  // the taken one, not whatever the pointer crosses now
            m.Press(MenuButton.Back);
            Assert.AreEqual(Mode.EditTake, m.Mode);
            m.OnResult(new InteractionResult { Outcome = "selected", Beacons = new List<Beacon> { new Beacon { Id = "b8" } } });
            m.OnResult(new InteractionResult { Outcome = "moved" });
            Assert.AreEqual(Mode.EditTake, m.Mode);
            Assert.IsNull(m.TakenBeaconId);
            m.Press(MenuButton.Back);
            Assert.AreEqual(Mode.Off, m.Mode);
        }
    }

    [TestFixture]
    public class FramesTests
    {
        [Test]
        public void UnityToRosAsTheBackendDoes()
        {
            var p = RosAxes.FromUnity(new Vec3(1, 2, 3));
            Assert.AreEqual(new[] { 3.0, -1.0, 2.0 }, new[] { p.X, p.Y, p.Z });
            var facingForward = RosAxes.FromUnity(Quat.FromUnityYaw(0));
            Assert.That(Math.Abs(facingForward.W), Is.EqualTo(1.0).Within(1e-12));  // faces ROS +x
            var q = RosAxes.FromUnity(Quat.FromUnityYaw(30));
            double rosYaw = Math.Atan2(2 * (q.W * q.Z + q.X * q.Y), 1 - 2 * (q.Y * q.Y + q.Z * q.Z)) * 180 / Math.PI;
            Assert.That(rosYaw, Is.EqualTo(-30).Within(1e-9));  // ROS yaw = -Unity yaw
            var back = RosAxes.ToUnity(RosAxes.FromUnity(new Vec3(0.5, -1, 2)));
            Assert.AreEqual(new[] { 0.5, -1.0, 2.0 }, new[] { back.X, back.Y, back.Z });
        }

        [Test]
        public void WorldPointsExpressedInTheImageTargetFrame()
        {
            var target = new TargetPose(new Vec3(1, 0, 2), Quat.FromUnityYaw(90));  // target turned to face world +x
            var local = target.WorldToTarget(new Vec3(2, 0, 2));  // 1 m along the target's forward
            Assert.That(local.X, Is.EqualTo(0).Within(1e-12));
            Assert.That(local.Z, Is.EqualTo(1).Within(1e-12));
            var world = target.TargetToWorld(local);
            Assert.That(world.X, Is.EqualTo(2).Within(1e-12));
            Assert.That(target.WorldToTarget(Quat.FromUnityYaw(120)).UnityYaw(), Is.EqualTo(30).Within(1e-9));
        }
    }

    [TestFixture]
    public class SseParserTests
    {
        [Test]
        public void ParsesEventsSplitAcrossChunksAndSkipsKeepAlives()
        {
            var p = new SseParser();
            var first = p.Feed("id: 4\r\nevent: BeaconCreated\r\ndata: {\"seq\":");
            Assert.AreEqual(0, first.Count);
            var rest = p.Feed("4}\r\n\r\n: ping\r\n\r\nid: 5\ndata: a\ndata: b\n\n");
            Assert.AreEqual(2, rest.Count);
            Assert.AreEqual("4", rest[0].Id);
            Assert.AreEqual("BeaconCreated", rest[0].Event);
            Assert.AreEqual("{\"seq\":4}", rest[0].Data);
            Assert.AreEqual("a\nb", rest[1].Data);
            Assert.AreEqual("5", p.LastEventId);
        }
    }
}
