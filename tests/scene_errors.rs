use std::path::Path;
const CAM: &str = "[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\n";
fn e(t: &str) -> String {
    match vkshade::scene::parse(t, Path::new("bad.toml"), Path::new("scenes")) {
        Ok(_) => "OK".into(),
        Err(e) => format!("{e}"),
    }
}
#[test]
fn probe() {
    for t in [
        format!("{CAM}[[lights]]\nkind = \"point\"\nposition = [0,1,0]\nattenuation = [0,0,0]\n"),
        "[camera\neye = [0, 0, 5]\n".to_string(),
        format!("[image]\nwidth = \"big\"\n{CAM}"),
        format!("foo = 1\n{CAM}"),
        format!("{CAM}zoom = 2\n"),
        format!("{CAM}[[objects]]\nshape = {{ kind = \"sphere\" }}\ncolour = 1\n"),
        format!("{CAM}[[objects]]\nshape = {{ kind = \"sphere\", segmnts = 3 }}\n"),
        format!("{CAM}[[objects]]\nshape = {{ kind = \"sphere\" }}\nscale = \"big\"\n"),
        format!("{CAM}[[objects]]\nmesh = \"no/such.obj\"\n"),
        format!("{CAM}[[lights]]\nkind = \"point\"\n"),
        format!("{CAM}fov_y_deg = nan\n"),
        "[image]\nwidth=3\n".to_string(),
    ] {
        println!("{}\n-----", e(&t));
    }
}
