// The client for every endpoint the headset uses.
using System;
using System.Collections.Generic;
using System.Text;
using System.Threading.Tasks;

namespace MRPoS.Core
{
    public class ApiException : Exception
    {
        /// <summary>The HTTP status; 0 when no answer came at all (see <see cref="IsConnectionError"/>).</summary>
        public readonly int Status;
        public readonly Problem Problem;

        public ApiException(int status, Problem problem, string body)
            : base(problem != null && problem.Detail != null ? problem.Detail : ("HTTP " + status + ": " + body))
        {
            Status = status;
            Problem = problem;
        }

        /// <summary>The server was not reached (wrong URL, no network, or plain HTTP that the player refuses).</summary>
        public bool IsConnectionError { get { return Status == 0; } }
    }

    /// <summary>A resource with the stream version the server sent as its ETag.</summary>
    public class Versioned<T>
    {
        public T Value;
        public string ETag;
    }

    public sealed class MrposClient
    {
        readonly ITransport _transport;
        readonly string _token;
        /// <summary>How long each request may go unanswered (the event stream is watched instead).</summary>
        public RequestTimeouts Timeouts = new RequestTimeouts();

        public MrposClient(ITransport transport, string token)
        {
            _transport = transport;
            _token = token;
        }

        async Task<TransportResponse> Send(string method, string path, byte[] body = null, string contentType = null,
                                           Dictionary<string, string> headers = null)
        {
            var request = new TransportRequest { Method = method, Path = path, Body = body, ContentType = contentType };
            request.TimeoutS = Timeouts.For(request);
            request.Headers["Authorization"] = "Bearer " + _token;
            if (headers != null) foreach (var h in headers) request.Headers[h.Key] = h.Value;
            var response = await _transport.SendAsync(request).ConfigureAwait(false);
            if (response.Status == 0)
            {
                // UnityWebRequest reports "could not connect" as status 0 with its reason in the body
                throw new ApiException(0, null, "the server cannot be reached (" + (string.IsNullOrEmpty(response.Body)
                    ? "no answer" : response.Body) + "); check the backend URL, the network, and that HTTP is allowed or HTTPS is used");
            }
            if (response.Status >= 400)
            {
                Problem problem = null;
                try { problem = Json.Read<Problem>(response.Body); } catch (Exception) { }
                throw new ApiException(response.Status, problem, response.Body);
            }
            return response;
        }

        /// <summary>The body as <typeparamref name="T"/>; an answer that is not that JSON is an ApiException, not a crash.</summary>
        static T Parse<T>(TransportResponse r)
        {
            try { return Json.Read<T>(r.Body); }
            catch (Exception e)
            {
                throw new ApiException(r.Status, null, "the answer is not the JSON expected (" + e.GetType().Name + "): " +
                    (r.Body.Length > 200 ? r.Body.Substring(0, 200) : r.Body));
            }
        }

        Task<TransportResponse> SendJson<T>(string method, string path, T body, Dictionary<string, string> headers = null)
        {
            return Send(method, path, Encoding.UTF8.GetBytes(Json.Write(body)), "application/json", headers);
        }

        /// <summary>The whole room in one read, with the event it is as of: follow the stream from there.</summary>
        public async Task<Room> ReadRoomAsync()
        {
            return Parse<Room>(await Send("GET", "/v1/state").ConfigureAwait(false));
        }

        /// <summary>Which log the server holds and its last event, cheaply (GET /v1/events, one event at most).</summary>
        public async Task<EventPage> LogAsync(long after)
        {
            return Parse<EventPage>(await Send("GET", "/v1/events?limit=1&after=" + after).ConfigureAwait(false));
        }

        public async Task<List<Label>> ListLabelsAsync()
        {
            return Parse<List<Label>>(await Send("GET", "/v1/labels").ConfigureAwait(false));
        }

        public async Task<Label> CreateLabelAsync(string name, Vec3 position, params string[] aliases)
        {
            var body = new LabelCreate { Name = name, Position = position, Aliases = new List<string>(aliases) };
            return Parse<Label>(await SendJson("POST", "/v1/labels", body).ConfigureAwait(false));
        }

        public async Task<List<Beacon>> ListBeaconsAsync()
        {
            return Parse<List<Beacon>>(await Send("GET", "/v1/beacons").ConfigureAwait(false));
        }

        public async Task<Versioned<Beacon>> GetBeaconAsync(string id)
        {
            var r = await Send("GET", "/v1/beacons/" + id).ConfigureAwait(false);
            string etag;
            r.Headers.TryGetValue("etag", out etag);
            return new Versioned<Beacon> { Value = Parse<Beacon>(r), ETag = etag };
        }

        /// <summary>
        /// Move a beacon; with <paramref name="ifMatch"/> the move is refused (412) if someone moved it since.
        /// <paramref name="placedInS"/>: moved by hand (the manual condition's Edit), the gesture's time.
        /// </summary>
        public async Task<Beacon> MoveBeaconAsync(string id, Vec3 position, Quat rotation, string ifMatch = null, double? placedInS = null)
        {
            var headers = new Dictionary<string, string>();
            if (ifMatch != null) headers["If-Match"] = ifMatch;
            var body = new BeaconPlace { Position = position, Rotation = rotation, PlacedInS = placedInS };
            return Parse<Beacon>(await SendJson("PATCH", "/v1/beacons/" + id, body, headers).ConfigureAwait(false));
        }

        /// <summary>A beacon placed by hand (the manual condition): <paramref name="placedInS"/> is the gesture's time.</summary>
        public async Task<Beacon> PlaceBeaconAsync(Vec3 position, Quat rotation, double? placedInS = null)
        {
            var body = new BeaconPlace { Position = position, Rotation = rotation, PlacedInS = placedInS };
            return Parse<Beacon>(await SendJson("POST", "/v1/beacons", body).ConfigureAwait(false));
        }

        /// <summary>What the experimenter sent this device to show now, or null.</summary>
        public async Task<ShownPrompt> CurrentPromptAsync()
        {
            var r = await Send("GET", "/v1/prompts/current").ConfigureAwait(false);
            return r.Body.Trim() == "null" ? null : Parse<ShownPrompt>(r);
        }

        /// <summary>This device finished the step (read the instructions, said the calibration prompts).</summary>
        public async Task<Prompt> PromptDoneAsync(long seq)
        {
            return Parse<Prompt>(await Send("POST", "/v1/prompts/" + seq + "/done").ConfigureAwait(false));
        }

        /// <summary>What the recogniser hears in <paramref name="wav"/> (the voice calibration; nothing is placed).</summary>
        public async Task<Transcription> SttAsync(byte[] wav)
        {
            var body = new MultipartBody().File("audio", "command.wav", "audio/wav", wav);
            return Parse<Transcription>(await Send("POST", "/v1/stt", body.ToArray(), body.ContentType).ConfigureAwait(false));
        }

        public async Task DeleteBeaconAsync(string id)
        {
            await Send("DELETE", "/v1/beacons/" + id).ConfigureAwait(false);
        }

        /// <summary>The headset's "undo": takes back this token's latest change still in effect.</summary>
        public async Task<UndoResult> UndoAsync()
        {
            return Parse<UndoResult>(await Send("POST", "/v1/undo").ConfigureAwait(false));
        }

        /// <summary>The study trial running on this token, or null (the Stage button).</summary>
        public async Task<Trial> CurrentTrialAsync()
        {
            var r = await Send("GET", "/v1/trials/current").ConfigureAwait(false);
            return r.Body.Trim() == "null" ? null : Parse<Trial>(r);
        }

        /// <summary>The participant says they are done (allowed when the experimenter started the trial so).</summary>
        public async Task<Trial> EndTrialAsync(string id)
        {
            return Parse<Trial>(await Send("POST", "/v1/trials/" + id + "/end").ConfigureAwait(false));
        }

        /// <summary>One spoken command with its pointer samples (POST /v1/interactions).</summary>
        public async Task<InteractionResult> InteractAsync(InteractionRequest request, byte[] wav, string idempotencyKey = null)
        {
            var body = new MultipartBody().File("audio", "command.wav", "audio/wav", wav).Field("request", Json.Write(request));
            var headers = new Dictionary<string, string>();
            if (idempotencyKey != null) headers["Idempotency-Key"] = idempotencyKey;
            var r = await Send("POST", "/v1/interactions", body.ToArray(), body.ContentType, headers).ConfigureAwait(false);
            return Parse<InteractionResult>(r);
        }

        public async Task<Navigation> GoAsync(string beaconId)
        {
            return Parse<Navigation>(await Send("POST", "/v1/beacons/" + beaconId + "/go").ConfigureAwait(false));
        }

        public async Task<Navigation> GetNavigationAsync(string id)
        {
            return Parse<Navigation>(await Send("GET", "/v1/navigations/" + id).ConfigureAwait(false));
        }

        public async Task<Navigation> CancelNavigationAsync(string id)
        {
            return Parse<Navigation>(await Send("POST", "/v1/navigations/" + id + "/cancel").ConfigureAwait(false));
        }

        /// <summary>
        /// Follow GET /v1/events/stream from <paramref name="after"/> until cancelled, calling
        /// <paramref name="onEvent"/> with each event (data is the event's JSON). Returns the last id seen,
        /// to pass as <paramref name="after"/> when reconnecting. With a <paramref name="watchdog"/>, a stream
        /// that goes silent past the server's pings is dropped with an ApiException saying so.
        /// </summary>
        public async Task<string> FollowEventsAsync(long after, Action<ServerSentEvent> onEvent, System.Threading.CancellationToken cancel,
                                                    StreamWatchdog watchdog = null, Func<double> clock = null)
        {
            var streaming = _transport as IStreamingTransport;
            if (streaming == null) throw new NotSupportedException("this transport cannot stream; poll GET /v1/events instead");
            var parser = new SseParser();
            var request = new TransportRequest { Path = "/v1/events/stream?after=" + after };
            request.Headers["Authorization"] = "Bearer " + _token;
            request.Headers["Accept"] = "text/event-stream";
            var now = clock ?? Seconds;
            using (var linked = System.Threading.CancellationTokenSource.CreateLinkedTokenSource(cancel))
            {
                bool silent = false;
                Task watch = null;
                if (watchdog != null)
                {
                    watchdog.Heard(now());
                    watch = Watch(watchdog, now, linked, () => silent = true);
                }
                int status = await streaming.StreamAsync(request, text =>
                {
                    if (watchdog != null) watchdog.Heard(now());
                    foreach (var e in parser.Feed(text)) onEvent(e);
                }, linked.Token).ConfigureAwait(false);
                linked.Cancel();  // stops the watch
                if (watch != null) await watch.ConfigureAwait(false);
                if (silent)
                    throw new ApiException(0, null, "the event stream went silent (nothing for " + watchdog.SilentAfterS + " s, not even the server's ping); reconnecting");
                if (status == 0 && !cancel.IsCancellationRequested) throw new ApiException(0, null, "the event stream could not connect");
                if (status >= 400) throw new ApiException(status, null, "event stream refused");
                return parser.LastEventId;
            }
        }

        static readonly System.Diagnostics.Stopwatch Clock = System.Diagnostics.Stopwatch.StartNew();

        static double Seconds() { return Clock.Elapsed.TotalSeconds; }

        static async Task Watch(StreamWatchdog watchdog, Func<double> now, System.Threading.CancellationTokenSource stream, Action barked)
        {
            while (!stream.IsCancellationRequested)
            {
                try { await Task.Delay(TimeSpan.FromSeconds(watchdog.CheckEveryS), stream.Token).ConfigureAwait(false); }
                catch (OperationCanceledException) { return; }
                if (watchdog.Silent(now()))
                {
                    barked();
                    stream.Cancel();
                    return;
                }
            }
        }

        public async Task<List<Robot>> ListRobotsAsync()
        {
            return Parse<List<Robot>>(await Send("GET", "/v1/robots").ConfigureAwait(false));
        }
    }
}
