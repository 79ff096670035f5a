//! A small valid NairnMPM input whose sections tests replace, and checks on the errors.

#![allow(dead_code)]

/// A minimal valid 2D input: 10 × 10 mm grid of 1 mm cells, one body of material "A".
pub struct Xml {
    pub analysis: &'static str,
    pub header: String,
    pub mpm: String,
    pub mesh: String,
    pub points: String,
    pub materials: String,
    pub extra: String,
}

impl Default for Xml {
    fn default() -> Self {
        Xml {
            analysis: "10",
            header: String::new(),
            mpm: r#"<MaxTime units="ms">1</MaxTime>"#.into(),
            mesh: r#"<Grid xmin="0" xmax="10" ymin="0" ymax="10">
      <Horiz cellsize="1"/>
      <Vert cellsize="1"/>
    </Grid>"#
                .into(),
            points: r#"<Body matname="A" vx="1">
      <Rect xmin="1" xmax="9" ymin="1" ymax="9"/>
    </Body>"#
                .into(),
            materials: r#"<Material Type="1" Name="A">
    <rho>1</rho>
    <E>1</E>
    <nu>0.3</nu>
  </Material>"#
                .into(),
            extra: String::new(),
        }
    }
}

impl Xml {
    /// A minimal valid 3D input: 10 mm cube of 1 mm cells, one box body.
    pub fn three_d() -> Self {
        Xml {
            analysis: "12",
            mesh: r#"<Grid xmin="0" xmax="10" ymin="0" ymax="10" zmin="0" zmax="10">
      <Horiz cellsize="1"/>
      <Vert cellsize="1"/>
      <Depth cellsize="1"/>
    </Grid>"#
                .into(),
            points: r#"<Body matname="A" vx="1">
      <Box xmin="1" xmax="9" ymin="1" ymax="9" zmin="1" zmax="9"/>
    </Body>"#
                .into(),
            ..Default::default()
        }
    }

    pub fn build(&self) -> String {
        format!(
            r#"<?xml version='1.0'?>
<!DOCTYPE JANFEAInput SYSTEM "NairnMPM.dtd"
[
 <!ENTITY cs "1">
]>
<JANFEAInput version='3'>
  <Header>
    <Analysis>{}</Analysis>
    {}
  </Header>
  <MPMHeader>
    {}
  </MPMHeader>
  <Mesh output="file">
    {}
  </Mesh>
  <MaterialPoints>
    {}
  </MaterialPoints>
  {}
  {}
</JANFEAInput>
"#,
            self.analysis,
            self.header,
            self.mpm,
            self.mesh,
            self.points,
            self.materials,
            self.extra
        )
    }

    pub fn mpm(mut self, s: &str) -> Self {
        self.mpm = format!("{}\n    {s}", self.mpm);
        self
    }

    pub fn header(mut self, s: &str) -> Self {
        self.header = s.into();
        self
    }

    pub fn mesh(mut self, s: &str) -> Self {
        self.mesh = s.into();
        self
    }

    pub fn points(mut self, s: &str) -> Self {
        self.points = s.into();
        self
    }

    pub fn materials(mut self, s: &str) -> Self {
        self.materials = s.into();
        self
    }

    pub fn extra(mut self, s: &str) -> Self {
        self.extra = s.into();
        self
    }

    pub fn read(&self) -> fmpm_nairn::NairnInput {
        let xml = self.build();
        fmpm_nairn::read_str(&xml, "test.xml").unwrap_or_else(|e| panic!("{e}\n{xml}"))
    }
}

/// The 1-based line of the first occurrence of `needle`.
pub fn line_of(xml: &str, needle: &str) -> u32 {
    let i = xml
        .find(needle)
        .unwrap_or_else(|| panic!("'{needle}' not in\n{xml}"));
    xml[..i].matches('\n').count() as u32 + 1
}

/// Reads `xml` expecting an error at the line of `at`, about `element` (and `attribute`), whose
/// text contains every one of `says`. Returns the message.
pub fn expect_error(
    xml: &Xml,
    at: &str,
    element: &str,
    attribute: Option<&str>,
    says: &[&str],
) -> String {
    let text = xml.build();
    let e = match fmpm_nairn::read_str(&text, "test.xml") {
        Ok(_) => panic!("expected an error about <{element}> in\n{text}"),
        Err(e) => e,
    };
    let msg = e.to_string();
    assert_eq!(e.file, "test.xml", "{msg}");
    assert_eq!(e.line, line_of(&text, at), "{msg}");
    assert!(e.column >= 1, "{msg}");
    assert_eq!(e.element.as_deref(), Some(element), "{msg}");
    assert_eq!(e.attribute.as_deref(), attribute, "{msg}");
    let prefix = match attribute {
        Some(a) => format!(
            "test.xml:{}:{}: <{element}> attribute '{a}': ",
            e.line, e.column
        ),
        None => format!("test.xml:{}:{}: <{element}>: ", e.line, e.column),
    };
    assert!(
        msg.starts_with(&prefix),
        "'{msg}' should start with '{prefix}'"
    );
    for s in says {
        assert!(msg.contains(s), "'{msg}' should say '{s}'");
    }
    msg
}
