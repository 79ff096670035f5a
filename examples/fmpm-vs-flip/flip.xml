<?xml version='1.0'?>
<!DOCTYPE JANFEAInput SYSTEM "NairnMPM.dtd"
[
 <!ENTITY modulus "1.0">  <!-- Young's modulus of the disks (MPa) -->
 <!ENTITY nu "0.33">      <!-- Poisson's ratio -->
 <!ENTITY rho "1.5">      <!-- density (g/cm^3); wave speed sqrt(E/rho) = 25.8 m/s -->
 <!ENTITY vel "2500">     <!-- approach speed of each disk (mm/s), about 10 % of the wave speed -->
 <!ENTITY cfl "0.2">      <!-- Courant number (TimeFactor); high FMPM orders need < 0.5 -->
 <!ENTITY maxtime "10">   <!-- end time (ms): one impact, then free flight -->
 <!ENTITY gtime "0.02">   <!-- global archive interval (ms), about 3 time steps -->
 <!ENTITY cs "1">         <!-- cell size (mm); the disks are 30 mm across -->
 <!ENTITY hmax "52">      <!-- half-width of the grid (mm) -->
 <!ENTITY vmax "24">      <!-- half-height of the grid (mm) -->
 <!ENTITY probe "-16,0">  <!-- the particle whose stress and velocity are archived: the left disk's centre -->
]>
<JANFEAInput version='3'>
  <!-- examples/fmpm-vs-flip: two elastic disks, 2 mm apart, in a head-on impact at 2 x 2500 mm/s
       (plane strain, one velocity field, so the disks stick while in contact and separate when
       the contact goes into tension). The five inputs of this folder differ only in the
       particle update; this one is FLIP:
       FLIP on every step (no custom task): the particle velocity is updated by the grid
       acceleration only, so nothing filters the grid-to-particle null-space noise.
       Run all five and plot them with ./run.sh (see README.md). -->
  <Header>
    <Description>
Two elastic disks (diameter 30 mm) in a head-on impact at 2 x 2500 mm/s; particle update FLIP
    </Description>
    <Analysis>10</Analysis>
  </Header>

  <MPMHeader>
    <MaxTime units="ms">&maxtime;</MaxTime>
    <TimeFactor>&cfl;</TimeFactor>
    <ArchiveTime units="ms">&maxtime;</ArchiveTime>
    <ArchiveRoot>out/flip.</ArchiveRoot>
    <GlobalArchiveTime units="ms">&gtime;</GlobalArchiveTime>
    <GlobalArchive type="Kinetic Energy"/>
    <GlobalArchive type="Strain Energy"/>
    <GlobalArchive type="sxx" pt="&probe;"/>
    <GlobalArchive type="velx" pt="&probe;"/>
    <GlobalArchive type="velx" matname="Left disk"/>
    <GIMP type="uGIMP"/>
  </MPMHeader>

  <Mesh output="file">
    <Grid xmin="-&hmax;" xmax="&hmax;" ymin="-&vmax;" ymax="&vmax;">
      <Horiz cellsize="&cs;" symmin="-&hmax;" symmax="&hmax;"/>
      <Vert cellsize="&cs;" symmin="-&vmax;" symmax="&vmax;"/>
    </Grid>
  </Mesh>

  <MaterialPoints>
    <Body matname="Left disk" thick="1" vx="&vel;" vy="0">
      <Oval xmin="-31" xmax="-1" ymin="-15" ymax="15"/>
    </Body>
    <Body matname="Right disk" thick="1" vx="-&vel;" vy="0">
      <Oval xmin="1" xmax="31" ymin="-15" ymax="15"/>
    </Body>
  </MaterialPoints>

  <Material Type="1" Name="Left disk">
    <rho>&rho;</rho>
    <E>&modulus;</E>
    <nu>&nu;</nu>
  </Material>

  <Material Type="1" Name="Right disk">
    <rho>&rho;</rho>
    <E>&modulus;</E>
    <nu>&nu;</nu>
  </Material>

  <!-- No <CustomTasks>: NairnMPM's default particle update is FLIP. -->
</JANFEAInput>
