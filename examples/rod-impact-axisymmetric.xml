<?xml version='1.0'?>
<!DOCTYPE JANFEAInput SYSTEM "NairnMPM.dtd"
[
 <!ENTITY vel "1000">     <!-- impact speed (mm/s) -->
]>
<JANFEAInput version='3'>
  <!-- An axisymmetric (R, Z) elastic rod, radius 3 mm and length 6 mm, hitting a rigid wall
       (the symmetry plane z = 0) at 1000 mm/s. The axis r = 0 is an implied symmetry plane.
       Masses, energies and forces in the archives are per radian. -->
  <Header>
    <Description>
Axisymmetric rod impact on a rigid wall (lCPDI)
    </Description>
    <Analysis>13</Analysis>
  </Header>
  <MPMHeader>
    <MaxTime units="ms">0.6</MaxTime>
    <ArchiveTime units="ms">0.05</ArchiveTime>
    <ArchiveRoot>out/rod.</ArchiveRoot>
    <GlobalArchiveTime units="ms">0.01</GlobalArchiveTime>
    <GlobalArchive type="vely"/>
    <GlobalArchive type="Kinetic Energy"/>
    <GlobalArchive type="Strain Energy"/>
    <GlobalArchive type="syy"/>
    <GlobalArchive type="reactiony"/>
    <GIMP type="lCPDI"/>
  </MPMHeader>
  <Mesh output="file">
    <Grid xmin="0" xmax="5" ymin="0" ymax="9">
      <Horiz cellsize="0.5"/>
      <Vert cellsize="0.5" symmin="0"/>
    </Grid>
  </Mesh>
  <MaterialPoints>
    <Body matname="Rod" vx="0" vy="-&vel;">
      <Rect xmin="0" xmax="3" ymin="0" ymax="6"/>
    </Body>
  </MaterialPoints>
  <Material Type="1" Name="Rod">
    <rho>1.5</rho>
    <E>1.0</E>
    <nu>0.3</nu>
  </Material>
</JANFEAInput>
