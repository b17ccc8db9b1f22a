using System;
using System.Text;
using System.Threading;
using System.Threading.Tasks;
using MRPoS.Core;
using UnityEngine.Networking;

namespace MRPoS.Unity
{
    /// <summary>
    /// ITransport over UnityWebRequest, which works on HoloLens (UWP/IL2CPP) where HttpClient may not.
    /// A request that gets no answer at all has status 0 and UnityWebRequest's reason as its body:
    /// MrposClient turns that into an ApiException whose message says what to check.
    /// </summary>
    public sealed class UnityWebRequestTransport : IStreamingTransport
    {
        readonly string _baseUrl;

        public UnityWebRequestTransport(string baseUrl) { _baseUrl = baseUrl.TrimEnd('/'); }

        UnityWebRequest Make(TransportRequest request, DownloadHandler download)
        {
            var www = new UnityWebRequest(_baseUrl + request.Path, request.Method) { downloadHandler = download };
            // whole seconds (UnityWebRequest's unit); 0 is its "no limit", which the event stream keeps
            if (request.TimeoutS > 0) www.timeout = Math.Max(1, (int)Math.Ceiling(request.TimeoutS));
            if (request.Body != null)
            {
                www.uploadHandler = new UploadHandlerRaw(request.Body);
                www.SetRequestHeader("Content-Type", request.ContentType);
            }
            foreach (var h in request.Headers) www.SetRequestHeader(h.Key, h.Value);
            return www;
        }

        /// <summary>
        /// Starts <paramref name="www"/>, or disposes it and says why it could not start: a player whose
        /// "Allow downloads over HTTP" is Development only refuses http:// in a release build by throwing here,
        /// not by a ConnectionError.
        /// </summary>
        static UnityWebRequestAsyncOperation Start(UnityWebRequest www, out string refusal)
        {
            refusal = null;
            try { return www.SendWebRequest(); }
            catch (InvalidOperationException e)
            {
                www.Dispose();
                refusal = e.Message + " (an http:// backend in a release build needs Player ▸ Allow downloads over HTTP: Always allowed, or use https://)";
                return null;
            }
        }

        public Task<TransportResponse> SendAsync(TransportRequest request)
        {
            var done = new TaskCompletionSource<TransportResponse>();
            var www = Make(request, new DownloadHandlerBuffer());
            string refusal;
            var operation = Start(www, out refusal);
            if (operation == null)
            {
                done.SetResult(new TransportResponse { Status = 0, Body = refusal });
                return done.Task;
            }
            operation.completed += _ =>
            {
                var response = new TransportResponse { Status = (int)www.responseCode, Body = www.downloadHandler.text ?? "" };
                var headers = www.GetResponseHeaders();
                if (headers != null) foreach (var h in headers) response.Headers[h.Key.ToLowerInvariant()] = h.Value;
                if (www.result == UnityWebRequest.Result.ConnectionError)
                {
                    response.Status = 0;
                    response.Body = www.error ?? "connection error";  // e.g. "Insecure connection not allowed"
                    if (request.TimeoutS > 0 && response.Body.IndexOf("timeout", StringComparison.OrdinalIgnoreCase) >= 0)
                        response.Body = RequestTimeouts.Unanswered(request.TimeoutS);
                }
                www.Dispose();
                done.SetResult(response);
            };
            return done.Task;
        }

        /// <summary>The event stream on the device: a DownloadHandlerScript hands each piece of the body over as it arrives.</summary>
        public Task<int> StreamAsync(TransportRequest request, Action<string> onText, CancellationToken cancel)
        {
            var done = new TaskCompletionSource<int>();
            var handler = new StreamingHandler(onText);
            var www = Make(request, handler);
            string refusal;
            var operation = Start(www, out refusal);
            if (operation == null)
            {
                done.SetResult(0);
                return done.Task;
            }
            var registration = cancel.Register(() => { if (!www.isDone) www.Abort(); });
            operation.completed += _ =>
            {
                registration.Dispose();
                int status = www.result == UnityWebRequest.Result.ConnectionError ? 0 : (int)www.responseCode;
                www.Dispose();
                done.SetResult(status);
            };
            return done.Task;
        }

        sealed class StreamingHandler : DownloadHandlerScript
        {
            readonly Action<string> _onText;
            readonly Decoder _utf8 = Encoding.UTF8.GetDecoder();

            // A preallocated buffer: ReceiveData is then called with pieces of at most its size.
            public StreamingHandler(Action<string> onText) : base(new byte[4096]) { _onText = onText; }

            protected override bool ReceiveData(byte[] data, int dataLength)
            {
                var chars = new char[_utf8.GetCharCount(data, 0, dataLength)];
                _utf8.GetChars(data, 0, dataLength, chars, 0);  // keeps a UTF-8 sequence split across pieces
                if (chars.Length > 0) _onText(new string(chars));
                return true;
            }
        }
    }
}
