// JSON through the base library's DataContractJsonSerializer (in Mono and in Unity's .NET profile).
using System.IO;
using System.Runtime.Serialization.Json;
using System.Text;

namespace MRPoS.Core
{
    public static class Json
    {
        static readonly DataContractJsonSerializerSettings Settings =
            new DataContractJsonSerializerSettings { UseSimpleDictionaryFormat = true };

        public static string Write<T>(T value)
        {
            using (var s = new MemoryStream())
            {
                new DataContractJsonSerializer(typeof(T), Settings).WriteObject(s, value);
                return Encoding.UTF8.GetString(s.ToArray());
            }
        }

        public static T Read<T>(string json)
        {
            using (var s = new MemoryStream(Encoding.UTF8.GetBytes(json)))
            {
                return (T)new DataContractJsonSerializer(typeof(T), Settings).ReadObject(s);
            }
        }
    }
}
