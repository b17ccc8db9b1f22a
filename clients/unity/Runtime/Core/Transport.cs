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

    public sealed class HttpClientTransport : ITransport
    {
        readonly HttpClient _http;

        public HttpClientTransport(string baseUrl)
        {
            _http = new HttpClient { BaseAddress = new System.Uri(baseUrl.TrimEnd('/') + "/") };
        }

        public async Task<TransportResponse> SendAsync(TransportRequest request)
        {
            var message = new HttpRequestMessage(new HttpMethod(request.Method), request.Path.TrimStart('/'));
            if (request.Body != null)
            {
                message.Content = new ByteArrayContent(request.Body);
                message.Content.Headers.ContentType = MediaTypeHeaderValue.Parse(request.ContentType);
            }
            foreach (var h in request.Headers)
                message.Headers.TryAddWithoutValidation(h.Key, h.Value);
            using (var response = await _http.SendAsync(message).ConfigureAwait(false))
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
