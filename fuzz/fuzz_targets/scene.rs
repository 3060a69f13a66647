//! `scene.toml`: `Scene::parse` on arbitrary text; on success, the accessors `rca process`
//! uses are called for every material, surface and mode, and the scene's keyword lists go
//! through `LocalLayout::from_keywords` as `resolve_inputs` does. A comment line
//! `# --set SPEC` in the input is also given to `parse_sweep` (`rca sweep --set SPEC`), and
//! the first two values of the sweep to `Scene::parse_with`.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use rca_dump::{DEFAULT_PAIR_KEYWORDS, DEFAULT_WALL_KEYWORDS, LocalLayout, LocalSource};
use rca_scene::{Scene, parse_sweep};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let path = Path::new("fuzz/scene.toml");
    let scene = match Scene::parse(&text, path) {
        Ok(s) => s,
        Err(e) => {
            assert!(!e.to_string().is_empty());
            return;
        }
    };
    for (k, m) in scene.materials.iter().enumerate() {
        for &t in &m.types {
            assert_eq!(scene.material_of_type(t), Some(k));
        }
        for j in 0..scene.materials.len() {
            let c = scene.pair_correction(k, j);
            assert!(c.is_finite() && c > 0.0, "pair correction {c}");
        }
        for s in scene.surfaces.values() {
            let c = scene.wall_correction(k, s);
            assert!(c.is_finite() && c > 0.0, "wall correction {c}");
        }
    }
    let names: Vec<&String> = scene.surfaces.keys().collect();
    for a in &names {
        let s = scene.surface(a).expect("listed surface");
        if let Some(g) = &s.geometry {
            let _ = g.distance([0.0, 0.0, 0.0]);
            let _ = g.name();
        }
        for b in &names {
            let r = scene.report_for(a, b);
            assert!(r.length_scale > 0.0 && r.parallel > 0.0 && r.series > 0.0);
        }
    }
    assert!(scene.surface("\u{0}no such surface").is_err());
    for spec in text
        .lines()
        .filter_map(|l| l.strip_prefix("# --set "))
        .take(2)
    {
        match parse_sweep(&scene, spec) {
            Ok(sweep) => {
                assert!(!sweep.values.is_empty());
                assert!(sweep.values.iter().all(|v| v.is_finite()));
                for &v in sweep.values.iter().take(2) {
                    let _ =
                        Scene::parse_with(&text, path, &sweep.key, v).map_err(|e| e.to_string());
                }
            }
            Err(m) => assert!(!m.to_string().is_empty()),
        }
    }
    for (source, kw, default) in [
        (
            LocalSource::Pair,
            &scene.dump.pair_keywords,
            DEFAULT_PAIR_KEYWORDS,
        ),
        (
            LocalSource::Wall,
            &scene.dump.wall_keywords,
            DEFAULT_WALL_KEYWORDS,
        ),
    ] {
        let _ = match kw {
            Some(k) => LocalLayout::from_keywords(source, k),
            None => LocalLayout::from_keywords(source, default),
        };
    }
});
