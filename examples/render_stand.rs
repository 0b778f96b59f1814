//! One picture of HRP-4 standing in half-sitting, from the side (`cargo run --release
//! --example render_stand -- OUT.png`).

use wbc_player::sim::{load, render};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "stand.png".into());
    let mut model = load::load_bundled(wbc_model::assets::SCENE_FLOOR)?;
    let opts = render::PictureOptions::default();
    render::prepare_model(&mut model, &opts)?;
    let mut data = model.make_data();
    let key = model
        .name_to_id(mujoco_rs::prelude::MjtObjBase::mjOBJ_KEY, "half_sitting")
        .ok_or("no key frame")?;
    data.reset_keyframe(key)?;
    data.forward();
    let mut r = render::FrameRenderer::new(&model, &opts)?;
    let t = std::time::Instant::now();
    let rgb = r.frame(&mut data)?.to_vec();
    eprintln!("one frame in {:.1} ms", t.elapsed().as_secs_f64() * 1e3);
    let img = render::Image {
        width: opts.width,
        height: opts.height,
        rgb,
    };
    std::fs::write(&out, render::png_bytes(&img, true)?)?;
    println!("wrote {out}");
    Ok(())
}
