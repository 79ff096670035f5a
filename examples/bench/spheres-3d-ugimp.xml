<?xml version='1.0'?>
<!DOCTYPE JANFEAInput SYSTEM "NairnMPM.dtd"
[
 <!ENTITY vel "2500">     <!-- approach speed of each sphere (mm/s) -->
 <!ENTITY cs "0.5">       <!-- cell size (mm): about 274,000 particles -->
]>
<JANFEAInput version='3'>
  <!-- Benchmark: two elastic spheres (diameter 16 mm) in a head-on impact, 3D, uGIMP. -->
  <Header>
    <Description>
Benchmark: two elastic spheres in a head-on impact (3D, uGIMP, USAVG+)
    </Description>
    <Analysis>12</Analysis>
  </Header>
  <MPMHeader>
    <MaxTime units="ms">6</MaxTime>
    <ArchiveTime units="ms">1</ArchiveTime>
    <ArchiveRoot>out/spheres.</ArchiveRoot>
    <GlobalArchiveTime units="ms">0.15</GlobalArchiveTime>
    <GlobalArchive type="velx" matname="Sphere 1"/>
    <GlobalArchive type="Kinetic Energy"/>
    <GlobalArchive type="Strain Energy"/>
    <GIMP type="uGIMP"/>
  </MPMHeader>
  <Mesh output="file">
    <Grid xmin="-32" xmax="32" ymin="-10" ymax="10" zmin="-10" zmax="10">
      <Horiz cellsize="&cs;"/>
      <Vert cellsize="&cs;"/>
      <Depth cellsize="&cs;"/>
    </Grid>
  </Mesh>
  <MaterialPoints>
    <Body matname="Sphere 1" vx="&vel;" vy="0" vz="0">
      <Sphere xmin="-17" xmax="-1" ymin="-8" ymax="8" zmin="-8" zmax="8"/>
    </Body>
    <Body matname="Sphere 2" vx="-&vel;" vy="0" vz="0">
      <Sphere xmin="1" xmax="17" ymin="-8" ymax="8" zmin="-8" zmax="8"/>
    </Body>
  </MaterialPoints>
  <Material Type="1" Name="Sphere 1">
    <rho>1.5</rho>
    <E>1.0</E>
    <nu>0.33</nu>
  </Material>
  <Material Type="1" Name="Sphere 2">
    <rho>1.5</rho>
    <E>1.0</E>
    <nu>0.33</nu>
  </Material>
</JANFEAInput>
