<!-- IL2CPP strips code it cannot see used: DataContractJsonSerializer reaches MRPoS.Core's models and
     the serialisation runtime only by reflection, so both are kept whole. Unity reads link.xml only under
     Assets/: Editor/PackageLinkXml.cs hands this one to the linker at build time. -->
<linker>
  <assembly fullname="MRPoS.Core" preserve="all"/>
  <assembly fullname="System.Runtime.Serialization" preserve="all"/>
  <assembly fullname="System.Xml" preserve="all"/>
</linker>
