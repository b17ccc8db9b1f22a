// The seam between the client and the network: HttpClient here and in the editor, UnityWebRequest on device.
using System.Collections.Generic;
using System.Net.Http;
using System.Net.Http.Headers;
using System.Threading.Tasks;

namespace MRPoS.Core
{
    public class TransportRequest
    {
        public string Method = "GET";
        public string Path;  // relative to the backend's base URL, e.g. "/v1/labels"
        public byte[] Body;
        public string ContentType;
        public Dictionary<string, string> Headers = new Dictionary<string, string>();
        /// <summary>Seconds to wait for the whole answer; 0: no limit (the event stream has its watchdog instead).</summary>
        public double TimeoutS;
    }

    /// <summary>
    /// How long a request may take before it counts as unanswered: a Wi-Fi that drops silently must not
    /// leave the headset waiting for ever. A spoken command is audio up and two speech models on the
    /// server, so it gets longer than a read.
    /// </summary>
    public sealed class RequestTimeouts
    {
        public double DefaultS = 10;
        public double InteractionS = 30;

        public double For(TransportRequest request)
        {
            // speech goes through the recognisers: /v1/interactions, and /v1/stt (the voice calibration)
            return request.Path.StartsWith("/v1/interactions", System.StringComparison.Ordinal)
                || request.Path.StartsWith("/v1/stt", System.StringComparison.Ordinal) ? InteractionS : DefaultS;
        }

        /// <summary>The body of the status-0 answer a timed-out request gets.</summary>
        public static string Unanswered(double seconds)
        {
            return "no answer within " + seconds.ToString("0.#", System.Globalization.CultureInfo.InvariantCulture) + " s";
        }
    }

    public class TransportResponse
    {
        public int Status;
        public string Body = "";
        public Dictionary<string, string> Headers = new Dictionary<string, string>();
    }

    public interface ITransport
    {
        Task<TransportResponse> SendAsync(TransportRequest request);
    }

    /// <summary>A transport that can hand over a response body as it arrives (for the event stream).</summary>
    public interface IStreamingTransport : ITransport
    {
        /// <summary>Calls <paramref name="onText"/> with each piece of the body until it ends or is cancelled; returns the status.</summary>
        Task<int> StreamAsync(TransportRequest request, System.Action<string> onText, System.Threading.CancellationToken cancel);
    }

    public sealed class HttpClientTransport : IStreamingTransport
    {
        readonly HttpClient _http;

        public HttpClientTransport(string baseUrl)
        {
            _http = new HttpClient { BaseAddress = new System.Uri(baseUrl.TrimEnd('/') + "/") };
            _http.Timeout = System.Threading.Timeout.InfiniteTimeSpan;  // the event stream stays open; callers cancel
        }

        public async Task<int> StreamAsync(TransportRequest request, System.Action<string> onText, System.Threading.CancellationToken cancel)
        {
            var message = Message(request);
            using (var response = await _http.SendAsync(message, HttpCompletionOption.ResponseHeadersRead, cancel).ConfigureAwait(false))
            using (var body = await response.Content.ReadAsStreamAsync().ConfigureAwait(false))
            using (var reader = new System.IO.StreamReader(body, System.Text.Encoding.UTF8))
            {
                if (!response.IsSuccessStatusCode) return (int)response.StatusCode;
                var buffer = new char[4096];
                using (cancel.Register(() => response.Dispose()))
                {
                    try
                    {
                        int n;
                        while (!cancel.IsCancellationRequested && (n = await reader.ReadAsync(buffer, 0, buffer.Length).ConfigureAwait(false)) > 0)
                            onText(new string(buffer, 0, n));
                    }
                    catch (System.Exception) when (cancel.IsCancellationRequested) { }
                }
                return (int)response.StatusCode;
            }
        }

        HttpRequestMessage Message(TransportRequest request)
        {
            var message = new HttpRequestMessage(new HttpMethod(request.Method), request.Path.TrimStart('/'));
            if (request.Body != null)
            {
                message.Content = new ByteArrayContent(request.Body);
                message.Content.Headers.ContentType = MediaTypeHeaderValue.Parse(request.ContentType);
            }
            foreach (var h in request.Headers)
                message.Headers.TryAddWithoutValidation(h.Key, h.Value);
            return message;
        }

        public async Task<TransportResponse> SendAsync(TransportRequest request)
        {
            var message = Message(request);
            using (var deadline = new System.Threading.CancellationTokenSource())
            {
                if (request.TimeoutS > 0) deadline.CancelAfter(System.TimeSpan.FromSeconds(request.TimeoutS));
                try { return await Answer(message, deadline.Token).ConfigureAwait(false); }
                catch (System.OperationCanceledException)
                {
                    return new TransportResponse { Status = 0, Body = RequestTimeouts.Unanswered(request.TimeoutS) };
                }
            }
        }

        async Task<TransportResponse> Answer(HttpRequestMessage message, System.Threading.CancellationToken deadline)
        {
            using (var response = await _http.SendAsync(message, deadline).ConfigureAwait(false))
            {
                var result = new TransportResponse
                {
                    Status = (int)response.StatusCode,
                    Body = await response.Content.ReadAsStringAsync().ConfigureAwait(false),
                };
                foreach (var h in response.Headers) result.Headers[h.Key.ToLowerInvariant()] = string.Join(",", h.Value);
                foreach (var h in response.Content.Headers) result.Headers[h.Key.ToLowerInvariant()] = string.Join(",", h.Value);
                return result;
            }
        }
    }
}
