use photonscope::*;
fn main() {
    let (scene, settings) = load_scene(std::path::Path::new("scenes/cornell.json")).unwrap();
    let r = scene.camera.ray(256.0, 256.0, 512, 512);
    println!("ray {:?}", r);
    println!("hit {:?}", scene.geometry.intersect(&r, f32::INFINITY));
    println!(
        "bounds {:?} prims {}",
        scene.geometry.bounds(),
        scene.geometry.primitive_count()
    );
    let r = scene.camera.ray(20.0, 256.0, 512, 512);
    println!("hit {:?}", scene.geometry.intersect(&r, f32::INFINITY));
    let maps = build_maps(&scene, &settings, BuildOptions::default(), &Silent);
    let p = maps.global.map.get(0);
    println!(
        "{:?} {:?} {:?} {:?}",
        p.position(),
        p.power(),
        p.wi(),
        p.normal()
    );
}
