<?xml version='1.0'?>
<!DOCTYPE JANFEAInput SYSTEM "NairnMPM.dtd"
[
 <!ENTITY modulus "1.0">  <!-- Young's modulus of the disks (MPa) -->
 <!ENTITY nu "0.33">      <!-- Poisson's ratio -->
 <!ENTITY rho "1.5">      <!-- density (g/cm^3) -->
 <!ENTITY vel "2500">     <!-- approach speed of each disk (mm/s) -->
 <!ENTITY maxtime "20">   <!-- end time (ms) -->
 <!ENTITY atime "0.5">    <!-- archive interval (ms) -->
 <!ENTITY cs "2">         <!-- cell size in the areas of interest (mm); the disks are 30 mm across -->
 <!ENTITY hmax "52">      <!-- half-width of the grid (mm) -->
 <!ENTITY vmax "24">      <!-- half-height of the grid (mm) -->
]>
<JANFEAInput version='3'>
  <!-- The main example (two-disks.xml) on a tartan grid: 2 mm cells in one area of interest
       around each disk, cells growing linearly (ratio 1.5) between and outside them, and
       extra border cells (nairnmpm-behaviour-cpdi-axisym-tartan.md §2.3 gives this grid's
       nodes). The disks collide in the 4.4 mm cells between the areas.
       Run it as the README runs two-disks.xml, with this file instead.
       Outputs go to examples/out/tartan.* -->
  <Header>
    <Description>
Two identical elastic disks (diameter 30 mm) in a head-on impact at 2 x 2500 mm/s, tartan grid
    </Description>
    <Analysis>10</Analysis>
  </Header>

  <MPMHeader>
    <MaxTime units="ms">&maxtime;</MaxTime>
    <ArchiveTime units="ms">&atime;</ArchiveTime>
    <ArchiveRoot>out/tartan.</ArchiveRoot>
    <GlobalArchiveTime units="ms">&atime;</GlobalArchiveTime>
    <GlobalArchive type="velx" matname="Left disk"/>
    <GlobalArchive type="Kinetic Energy"/>
    <GlobalArchive type="Strain Energy"/>
    <GlobalArchive type="sxx"/>
    <GIMP type="uGIMP"/>
  </MPMHeader>

  <Mesh output="file">
    <Grid xmin="-&hmax;" xmax="&hmax;" ymin="-&vmax;" ymax="&vmax;">
      <Horiz rx="1.5" style="1" symmin="-&hmax;" symmax="&hmax;"/>
      <Vert symmin="-&vmax;" symmax="&vmax;"/>
      <AreaOfInterest x1="-46" x2="-14" nx="16" y1="-16" y2="16" ny="16"/>
      <AreaOfInterest x1="14" x2="46" nx="16" y1="-16" y2="16" ny="16"/>
      <Border xmin="2" xmax="1" ymin="0" ymax="2"/>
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
