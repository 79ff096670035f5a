<?xml version='1.0'?>
<!DOCTYPE JANFEAInput SYSTEM "NairnMPM.dtd"
[
 <!ENTITY modulus "1.0">  <!-- Young's modulus of the disks (MPa) -->
 <!ENTITY nu "0.33">      <!-- Poisson's ratio -->
 <!ENTITY rho "1.5">      <!-- density (g/cm^3) -->
 <!ENTITY vel "2500">     <!-- approach speed of each disk (mm/s) -->
 <!ENTITY maxtime "20">   <!-- end time (ms) -->
 <!ENTITY atime "0.5">    <!-- archive interval (ms) -->
 <!ENTITY cs "0.2">       <!-- cell size (mm): about 141,000 particles -->
 <!ENTITY hmax "52">      <!-- half-width of the grid (mm) -->
 <!ENTITY vmax "24">      <!-- half-height of the grid (mm) -->
]>
<JANFEAInput version='3'>
  <!-- fmpm's main example: two elastic disks in a head-on impact (plane strain).
       The disks approach, collide near t = 5.5 ms, rebound and separate; with symmetry
       planes on all four grid edges the rebounding disks meet the planes and come back.
       Run it with the command in the README.
       Outputs go to examples/out/: run.global (NairnMPM global archive), run.pvd with one
       .vtu per archive (open the .pvd in ParaView), and run.log. -->
  <Header>
    <Description>
Two identical elastic disks (diameter 30 mm) in a head-on impact at 2 x 2500 mm/s
    </Description>
    <Analysis>10</Analysis>
  </Header>

  <MPMHeader>
    <MaxTime units="ms">&maxtime;</MaxTime>
    <ArchiveTime units="ms">&atime;</ArchiveTime>
    <ArchiveRoot>out/run.</ArchiveRoot>
    <GlobalArchiveTime units="ms">&atime;</GlobalArchiveTime>
    <GlobalArchive type="velx" matname="Left disk"/>
    <GlobalArchive type="Kinetic Energy"/>
    <GlobalArchive type="Strain Energy"/>
    <GlobalArchive type="sxx"/>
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
      <Oval xmin="-45" xmax="-15" ymin="-15" ymax="15"/>
    </Body>
    <Body matname="Right disk" thick="1" vx="-&vel;" vy="0">
      <Oval xmin="15" xmax="45" ymin="-15" ymax="15"/>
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
</JANFEAInput>
