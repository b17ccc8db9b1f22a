using System;
using System.Collections.Generic;
using System.Net;
using System.Net.Sockets;
using System.Threading;
using System.Threading.Tasks;
using MRPoS.Core;
using NUnit.Framework;

namespace MRPoS.Core.Tests
{
    /// <summary>A network that drops silently: requests time out, a stream that stops talking is noticed.</summary>
    [TestFixture]
    public class NetworkFaultTests
    {
        /// <summary>Takes every request and never answers, as a Wi-Fi gone quiet does; remembers what it was sent.</summary>
        sealed class Silent : IStreamingTransport
        {
            public readonly List<TransportRequest> Sent = new List<TransportRequest>();
            public readonly List<string> Chunks = new List<string>();
            public double PingEveryS;  // > 0: the stream sends a keep-alive comment this often

            public Task<TransportResponse> SendAsync(TransportRequest request)
            {
                Sent.Add(request);
                return new TaskCompletionSource<TransportResponse>().Task;
            }

            public async Task<int> StreamAsync(TransportRequest request, Action<string> onText, CancellationToken cancel)
            {
                Sent.Add(request);
                try
                {
                    while (true)
                    {
                        await Task.Delay(TimeSpan.FromSeconds(PingEveryS > 0 ? PingEveryS : 3600), cancel);
                        if (PingEveryS > 0) onText(": ping\n\n");
                    }
                }
                catch (OperationCanceledException) { return 0; }
            }
        }

        [Test]
        public void EveryRequestCarriesATimeoutAndASpokenCommandALongerOne()
        {
            var t = new RequestTimeouts();
            Assert.AreEqual(10, t.For(new TransportRequest { Path = "/v1/labels" }));
            Assert.AreEqual(30, t.For(new TransportRequest { Path = "/v1/interactions" }));
            var silent = new Silent();
            var client = new MrposClient(silent, "t");
            client.ListLabelsAsync();
            client.InteractAsync(new InteractionRequest { Mode = "add" }, new byte[44]);
            Assert.AreEqual(new[] { 10.0, 30.0 }, new[] { silent.Sent[0].TimeoutS, silent.Sent[1].TimeoutS });
        }

        [Test]
        public void AServerThatTakesTheConnectionAndNeverAnswersIsAConnectionErrorInTime()
        {
            var listener = new TcpListener(IPAddress.Loopback, 0);
            listener.Start();
            try
            {
                int port = ((IPEndPoint)listener.LocalEndpoint).Port;
                var accepting = listener.AcceptTcpClientAsync();  // accepted, never answered
                var client = new MrposClient(new HttpClientTransport("http://127.0.0.1:" + port), "t");
                client.Timeouts.DefaultS = 0.5;
                var started = DateTime.UtcNow;
                var e = Assert.Throws<ApiException>(() => client.ListLabelsAsync().GetAwaiter().GetResult());
                Assert.IsTrue(e.IsConnectionError);
                StringAssert.Contains("no answer within 0.5 s", e.Message);
                Assert.That((DateTime.UtcNow - started).TotalSeconds, Is.LessThan(5));
                GC.KeepAlive(accepting);
            }
            finally { listener.Stop(); }
        }

        [Test]
        public void TheWatchdogBarksOnlyAfterTwoMissedPingsAndAMargin()
        {
            var dog = new StreamWatchdog(15, 5);
            Assert.AreEqual(35, dog.SilentAfterS);
            Assert.IsFalse(dog.Silent(1000), "nothing heard yet: not watching");
            dog.Heard(100);
            Assert.IsFalse(dog.Silent(134));
            Assert.IsTrue(dog.Silent(136));
            dog.Heard(136);
            Assert.IsFalse(dog.Silent(150));
            Assert.AreEqual(1.0, dog.CheckEveryS);
        }

        [Test]
        public void AStreamThatGoesSilentIsDroppedWithAReasonAndOneThatPingsIsKept()
        {
            var quiet = new Silent();
            var client = new MrposClient(quiet, "t");
            var started = DateTime.UtcNow;
            var e = Assert.Throws<ApiException>(() =>
                client.FollowEventsAsync(0, _ => { }, CancellationToken.None, new StreamWatchdog(0.2, 0.1)).GetAwaiter().GetResult());
            StringAssert.Contains("went silent", e.Message);
            Assert.That((DateTime.UtcNow - started).TotalSeconds, Is.LessThan(3));

            var pinging = new Silent { PingEveryS = 0.1 };
            using (var stop = new CancellationTokenSource(TimeSpan.FromSeconds(1.5)))
            {
                // pings every 0.1 s against a 0.5 s silence: followed until the caller stops it, no error
                var last = new MrposClient(pinging, "t").FollowEventsAsync(7, _ => { }, stop.Token, new StreamWatchdog(0.2, 0.1))
                    .GetAwaiter().GetResult();
                Assert.IsNull(last);
            }
            StringAssert.EndsWith("after=7", pinging.Sent[0].Path);
        }

        [Test]
        public void ACursorOfAnotherLogIsKnownAndForgotten()
        {
            var cursor = new EventCursor();
            Assert.IsTrue(cursor.OfAnotherLog("L1", 5), "nothing read yet");
            cursor.StartAt(40, "L1");
            Assert.IsFalse(cursor.OfAnotherLog("L1", 45));
            Assert.IsTrue(cursor.OfAnotherLog("L2", 45), "a new database: its seqs start at 1 again, a higher head is no excuse");
            cursor.Forget();
            Assert.IsFalse(cursor.Started);
            cursor.StartAt(40);  // a server that names no log
            Assert.IsFalse(cursor.OfAnotherLog(null, 40));
            Assert.IsTrue(cursor.OfAnotherLog(null, 12), "only a cursor past the end tells");
        }

        [Test]
        public void ARobotThatIsNotLocalisedHasNoPoseAndSaysSo()
        {
            var robots = Json.Read<List<Robot>>("[{\"robot_id\":\"r1\",\"pose\":null,\"age_s\":null,\"stale\":true,\"navigation\":null," +
                "\"condition\":{\"localised\":false,\"navigation_ready\":false,\"battery_pct\":41.6,\"charging\":true,\"docked\":null,\"age_s\":0.4}}]");
            var r = robots[0];
            Assert.IsNull(r.Pose);
            Assert.IsFalse(r.AgeS.HasValue);
            Assert.AreEqual("not localised: give it its initial pose \u00b7 Nav2 not active \u00b7 battery 42 %, charging", RobotCondition.Describe(r));
            var fine = Json.Read<Robot>("{\"robot_id\":\"r2\",\"pose\":{\"position\":{\"x\":0,\"y\":0,\"z\":0},\"rotation\":{\"x\":0,\"y\":0,\"z\":0,\"w\":1}}," +
                "\"age_s\":0.2,\"stale\":false,\"navigation\":null}");
            Assert.AreEqual("", RobotCondition.Describe(fine));
        }

        [Test]
        public void TheWireShapesOfTheLogTheCaptureAndA64BitUndo()
        {
            var room = Json.Read<Room>("{\"log\":\"abc\",\"seq\":3,\"labels\":[],\"beacons\":[]}");
            Assert.AreEqual("abc", room.Log);
            var page = Json.Read<EventPage>("{\"log\":\"abc\",\"events\":[],\"head\":9,\"next_after\":null}");
            Assert.AreEqual(9, page.Head);
            var undo = Json.Read<UndoResult>("{\"undone\":[5000000000],\"events\":[]}");
            Assert.AreEqual(5000000000L, undo.Undone[0]);
            StringAssert.Contains("\"capture\":\"listening\"", Json.Write(new InteractionRequest { Mode = "add" }));
            StringAssert.Contains("\"capture\":\"hold\"", Json.Write(new InteractionRequest { Mode = "add", Capture = Captures.Wire(Capture.Hold) }));
        }
    }
}
