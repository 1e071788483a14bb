//! `gsa view`: the run's page, opened in a real headless browser (Debian's chromium, which
//! `.ci/run` installs): it loads with no console message, draws every grain, a later frame
//! differs from the first, and a screenshot shows the colour bar.

use crate::cli::{decay_with_snapshots, gsa};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The browser, or a failure that says how to install it.
fn chromium() -> PathBuf {
    let found = ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .map(|b| Path::new("/usr/bin").join(b))
        .find(|p| p.exists());
    found.unwrap_or_else(|| {
        panic!("the viewer's browser test needs Debian's chromium: apt-get install chromium (.ci/run does)")
    })
}

/// Headless chromium on `url` with `args`: (stdout, stderr).
fn browse(url: &str, args: &[&str]) -> (String, String) {
    let out = Command::new(chromium())
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars"])
        .args(["--enable-logging=stderr", "--v=0", "--virtual-time-budget=4000"])
        .args(args)
        .arg(url)
        .output()
        .expect("chromium runs");
    assert!(out.status.success(), "chromium failed: {}", String::from_utf8_lossy(&out.stderr));
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The page's status line (JSON) after it drew the frame the URL asks for.
fn status(page: &Path, hash: &str) -> serde_json::Value {
    let url = format!("file://{}#{hash}", page.display());
    let (dom, log) = browse(&url, &["--dump-dom"]);
    let console: Vec<&str> = log.lines().filter(|l| l.contains(":CONSOLE")).collect();
    assert!(console.is_empty(), "console messages on {hash}: {console:?}");
    let s = dom
        .split("<pre id=\"status\">")
        .nth(1)
        .and_then(|s| s.split("</pre>").next())
        .unwrap_or_else(|| panic!("no status line in the page: {}", &dom[..dom.len().min(400)]));
    serde_json::from_str(&s.replace("&quot;", "\"")).unwrap_or_else(|e| panic!("{e}: {s}"))
}

#[test]
fn view_page_plays_the_run_in_a_headless_browser() {
    let (out, n) = decay_with_snapshots("view", 0.05);
    gsa(&["view", out.to_str().unwrap()], &out);
    let page = out.join("view.html");
    let html = std::fs::read_to_string(&page).unwrap();
    // Self-contained: nothing is fetched at view time.
    for remote in ["http://", "https://", "src=\"", "<link"] {
        assert!(!html.contains(remote), "view.html refers to {remote}");
    }
    let first = status(&page, "frame=0");
    let last = status(&page, "frame=last&field=dissipation");
    for s in [&first, &last] {
        assert_eq!(s["errors"], serde_json::json!([]), "{s}");
        assert_eq!(s["grains"], n, "{s}");
        assert_eq!(s["grains_drawn"], n, "{s}");
        assert_eq!(s["frames"], 7, "{s}");
    }
    assert_eq!(first["shapes_drawn"], 0, "spheres are discs");
    assert_eq!(first["frame"], 0);
    assert_eq!(last["frame"], 6);
    assert!((last["time_s"].as_f64().unwrap() - 0.3).abs() < 1e-6, "{last}");
    assert_eq!(last["field"], "dissipation");
    assert_ne!(first["checksum"], last["checksum"], "the last frame draws as the first");

    // The screenshot: the section canvas sits at the page's top left, its colour bar at
    // x 886..908, y 60..540 (view.html's BAR), yellow at the top and purple at the bottom.
    let shot = out.join("view.png");
    let url = format!("file://{}#frame=3", page.display());
    browse(&url, &["--window-size=960,900", &format!("--screenshot={}", shot.display())]);
    let img = png_rgb(&shot);
    let px = |x: usize, y: usize| img.2[(y * img.0 + x) * 3..][..3].to_vec();
    let near = |a: &[u8], b: [u8; 3]| a.iter().zip(b).all(|(x, y)| (*x as i32 - y as i32).abs() <= 12);
    assert!(near(&px(896, 62), [253, 231, 37]), "bar top {:?}", px(896, 62));
    assert!(near(&px(896, 537), [68, 1, 84]), "bar bottom {:?}", px(896, 537));
    assert!(near(&px(896, 300), [33, 144, 141]), "bar middle {:?}", px(896, 300));
    // Grains: coloured pixels inside the section, left of the bar (not white, not grey).
    let coloured = (0..600)
        .flat_map(|y| (0..860).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let p = px(x, y);
            let (lo, hi) = (*p.iter().min().unwrap() as i32, *p.iter().max().unwrap() as i32);
            hi - lo > 40
        })
        .count();
    // 60 grains of at least 0.8 mm radius drawn some 20 px per mm: thousands of pixels.
    assert!(coloured > 2000, "{coloured} coloured pixels in the section");
}

/// (width, height, RGB bytes) of a PNG.
fn png_rgb(p: &Path) -> (usize, usize, Vec<u8>) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(p).unwrap()));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    let (w, h) = (info.width as usize, info.height as usize);
    let ch = info.color_type.samples();
    let rgb = buf[..info.buffer_size()].chunks(ch).flat_map(|c| [c[0], c[1], c[2]]).collect();
    (w, h, rgb)
}

#[test]
fn a_superquadric_run_is_drawn_as_grain_outlines_in_the_headless_browser() {
    let dir = std::env::temp_dir().join(format!("gsa-view-shaped-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("drum.toml"), crate::shaped_charge::SHAPED_DRUM).unwrap();
    let out = dir.join("out");
    gsa(
        &[
            "drum",
            "--config",
            "drum.toml",
            "--out",
            "out",
            "--snapshots",
            "0.02",
        ],
        &dir,
    );
    gsa(&["view", out.to_str().unwrap()], &dir);
    let page = out.join("view.html");
    let s = status(&page, "frame=last");
    assert_eq!(s["errors"], serde_json::json!([]), "{s}");
    assert_eq!(s["grains"], 40, "{s}");
    assert_eq!(s["grains_drawn"], 40, "{s}");
    assert_eq!(
        s["shapes_drawn"], 40,
        "each grain drawn as its outline: {s}"
    );
    let first = status(&page, "frame=0");
    assert_ne!(
        first["checksum"], s["checksum"],
        "the grains move between frames"
    );
}
