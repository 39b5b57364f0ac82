//! `sdem view` end to end: the SVG of the PUMA 560 at q = 0 (structure, checked
//! against the published geometry), byte-identical output, a clear error for each
//! bad input, and the HTML page in a real browser (headless Chromium) against the
//! numeric reference.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use sdem_num::Oracle;

mod common;
use common::{example, sdem, text};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdem-view-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes the drawing of `robot` at `q` into `dir/file` and returns its text.
fn view(robot: &Path, q: &str, dir: &Path, file: &str) -> String {
    let path = dir.join(file);
    let out = sdem(&[
        "view",
        robot.to_str().unwrap(),
        "--q",
        q,
        "-o",
        path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    std::fs::read_to_string(&path).unwrap()
}

fn attr(n: &roxmltree::Node, name: &str) -> f64 {
    n.attribute(name)
        .unwrap_or_else(|| panic!("no {name} on {:?}", n.tag_name()))
        .parse()
        .unwrap()
}

fn has_class(n: &roxmltree::Node, class: &str) -> bool {
    n.attribute("class")
        .is_some_and(|c| c.split_whitespace().any(|w| w == class))
}

#[test]
fn puma560_svg_at_zero_has_every_part_where_the_geometry_puts_it() {
    let dir = scratch("svg");
    let svg = view(&example("puma560.toml"), "", &dir, "puma.svg");
    let doc = roxmltree::Document::parse(&svg).expect("the SVG is well-formed XML");
    let views: Vec<roxmltree::Node> = doc.descendants().filter(|n| has_class(n, "view")).collect();
    let names: Vec<&str> = views
        .iter()
        .map(|v| v.attribute("data-view").unwrap())
        .collect();
    assert_eq!(names, ["front", "side", "top", "iso"]);
    let scale = attr(&views[0], "data-scale");
    let joints: Vec<String> = (1..=6).map(|i| format!("j{i}")).collect();
    for v in &views {
        assert_eq!(attr(v, "data-scale"), scale, "one scale for every view");
        let inside = |class: &str| -> Vec<roxmltree::Node> {
            v.descendants().filter(|n| has_class(n, class)).collect()
        };
        // Joints: every one, revolute, each with its label.
        let drawn: Vec<&str> = inside("joint")
            .iter()
            .map(|n| n.attribute("data-name").unwrap())
            .collect();
        assert_eq!(drawn, joints, "{}", v.attribute("data-view").unwrap());
        assert_eq!(inside("revolute").len(), 6);
        assert_eq!(inside("prismatic").len(), 0);
        assert_eq!(inside("revolute-glyph").len(), 6);
        let labels: Vec<&str> = inside("label").iter().map(|n| n.text().unwrap()).collect();
        assert_eq!(labels, ["j1", "j2", "j3", "j4", "j5", "j6", "flange"]);
        // Links at q = 0: the upper arm (link2, j2 → j3), the offset to the forearm
        // (link3, d3 and a3) and the forearm (link4, d4). j1, j2 share an origin, as do
        // j5, j6 and the flange, so the other bodies have no length to draw.
        let links: Vec<(&str, &str)> = inside("link")
            .iter()
            .map(|n| {
                (
                    n.attribute("data-body").unwrap(),
                    n.attribute("data-to").unwrap(),
                )
            })
            .collect();
        assert_eq!(links, [("link2", "j3"), ("link3", "j4"), ("link4", "j5")]);
        // The flange triad: three lines.
        let frames = inside("frame");
        assert_eq!(frames.len(), 1);
        assert_eq!(frames[0].attribute("data-name"), Some("flange"));
        assert_eq!(frames[0].children().filter(|c| c.is_element()).count(), 3);
        // Centres of mass: the five bodies with mass, areas proportional to mass.
        let coms = inside("com");
        let bodies: Vec<&str> = coms
            .iter()
            .map(|n| n.attribute("data-body").unwrap())
            .collect();
        assert_eq!(bodies, ["link2", "link3", "link4", "link5", "link6"]);
        let ratio = |n: &roxmltree::Node| attr(n, "r").powi(2) / attr(n, "data-mass");
        for c in &coms {
            // Radii are written with two decimals: compare to that precision.
            let r = attr(c, "r");
            let expected = (ratio(&coms[0]) * attr(c, "data-mass")).sqrt();
            assert!((r - expected).abs() < 0.02, "{r} vs {expected}");
        }
        // The scale bar is as long as it says.
        let bar = inside("scale-bar");
        assert_eq!(bar.len(), 1);
        let line = bar[0].children().find(|c| c.has_tag_name("line")).unwrap();
        let length = attr(&line, "x2") - attr(&line, "x1");
        assert!((length - attr(&bar[0], "data-metres") * scale).abs() < 0.02);
    }

    // Published geometry (Corke's standard DH model): at q = 0, the wrist centre (j5)
    // and the flange are at (a2 + a3, −d3, d4) = (0.4521, −0.15005, 0.4318), and j4 at
    // (0.4521, −0.15005, 0).
    let origin_of = |v: &roxmltree::Node, joint: &str| -> (f64, f64) {
        let g = v
            .descendants()
            .find(|n| has_class(n, "joint") && n.attribute("data-name") == Some(joint))
            .unwrap();
        let c = g.children().find(|n| has_class(n, "joint-origin")).unwrap();
        (attr(&c, "cx"), attr(&c, "cy"))
    };
    let placed = |v: &roxmltree::Node, right: f64, up: f64| -> (f64, f64) {
        let o: Vec<f64> = v
            .attribute("data-origin")
            .unwrap()
            .split(' ')
            .map(|x| x.parse().unwrap())
            .collect();
        (o[0] + scale * right, o[1] - scale * up)
    };
    let close = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 0.02 && (a.1 - b.1).abs() < 0.02;
    let (front, side, top) = (&views[0], &views[1], &views[2]);
    assert!(close(origin_of(front, "j4"), placed(front, 0.4521, 0.0)));
    assert!(close(origin_of(front, "j5"), placed(front, 0.4521, 0.4318)));
    assert!(close(origin_of(side, "j5"), placed(side, -0.15005, 0.4318)));
    assert!(close(origin_of(top, "j4"), placed(top, 0.4521, -0.15005)));
    assert!(close(origin_of(front, "j1"), placed(front, 0.0, 0.0)));

    // The kinematic tree beside the views: every body and joint.
    let tree = doc.descendants().find(|n| has_class(n, "tree")).unwrap();
    let count = |class: &str| tree.descendants().filter(|n| has_class(n, class)).count();
    assert_eq!(count("tree-body"), 7);
    assert_eq!(count("tree-joint"), 6);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_closed_chain_draws_its_loop_dashed_and_a_prismatic_joint_its_double_bar() {
    let dir = scratch("loops");
    let svg = view(&example("slider_crank.toml"), "", &dir, "sc.svg");
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let front = doc
        .descendants()
        .find(|n| n.attribute("data-view") == Some("front"))
        .unwrap();
    let loops = front.descendants().filter(|n| has_class(n, "loop")).count();
    assert!(loops >= 1, "{svg}");
    let prismatic: Vec<roxmltree::Node> = front
        .descendants()
        .filter(|n| has_class(n, "prismatic"))
        .collect();
    assert!(!prismatic.is_empty());
    for p in &prismatic {
        let bars = p
            .children()
            .filter(|n| has_class(n, "prismatic-glyph"))
            .count();
        assert_eq!(bars, 2);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_same_input_gives_the_same_bytes() {
    let dir = scratch("determinism");
    let robot = example("puma560.toml");
    for ext in ["svg", "html"] {
        let q = "j2=-0.5,j3=0.25";
        let a = view(&robot, q, &dir, &format!("a.{ext}"));
        let b = view(&robot, q, &dir, &format!("b.{ext}"));
        assert_eq!(a, b, "{ext}");
        let other = view(&robot, "j2=-0.4", &dir, &format!("c.{ext}"));
        assert_ne!(a, other, "{ext}: the configuration shows");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_inputs_fail_with_a_clear_message_and_write_nothing() {
    let dir = scratch("bad");
    let robot = example("puma560.toml");
    let robot = robot.to_str().unwrap();
    let out_svg = dir.join("out.svg");
    let cases: [(&str, &str, &str); 6] = [
        (
            "j7=0.1",
            "out.svg",
            "which the robot does not have; its joints are: j1, j2",
        ),
        (
            "j1=fast",
            "out.svg",
            "the value `fast` of joint `j1` is not a finite number",
        ),
        ("j1=0.1,j1=0.2", "out.svg", "sets joint `j1` twice"),
        (
            "j1",
            "out.svg",
            "`j1` in --q is not of the form joint=value",
        ),
        ("j1=NaN", "out.svg", "not a finite number"),
        ("", "out.png", "the output must end in .svg or .html"),
    ];
    for (q, file, message) in cases {
        let path = dir.join(file);
        let out = sdem(&["view", robot, "--q", q, "-o", path.to_str().unwrap()]);
        let t = text(&out);
        assert_eq!(out.status.code(), Some(1), "{q}: {t}");
        assert!(t.contains(message), "{q}: {t}");
        assert!(!path.exists(), "{q}: nothing is written");
    }
    // A description that does not load: its diagnostic, and the file named.
    let broken = dir.join("broken.toml");
    std::fs::write(&broken, "name = \"x\"\n[[joint]]\nname = 3\n").unwrap();
    let out = sdem(&[
        "view",
        broken.to_str().unwrap(),
        "-o",
        out_svg.to_str().unwrap(),
    ]);
    let t = text(&out);
    assert_eq!(out.status.code(), Some(1), "{t}");
    assert!(t.contains("is not a valid robot description"), "{t}");
    assert!(!out_svg.exists());
    // A value outside the limits is drawn, with a warning.
    let out = sdem(&[
        "view",
        robot,
        "--q",
        "j2=-1.5",
        "-o",
        out_svg.to_str().unwrap(),
    ]);
    let t = text(&out);
    assert!(out.status.success(), "{t}");
    assert!(
        t.contains("warning: joint `j2` = -1.5 is outside its limits"),
        "{t}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The Chromium binary, or why the browser test cannot run.
fn chromium() -> Result<PathBuf, String> {
    if let Some(p) = std::env::var_os("SDEM_CHROMIUM") {
        return Ok(PathBuf::from(p));
    }
    for p in ["/usr/bin/chromium", "/usr/bin/chromium-browser"] {
        if Path::new(p).exists() {
            return Ok(PathBuf::from(p));
        }
    }
    Err(
        "no chromium at /usr/bin/chromium (install Debian's `chromium`, or set SDEM_CHROMIUM)"
            .into(),
    )
}

/// Runs headless Chromium on `url` with `extra` arguments and a fresh profile;
/// returns stdout. Fails after a minute.
fn headless(chromium: &Path, url: &str, extra: &[&str], profile: &Path) -> String {
    let mut child = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-dev-shm-usage",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("chromium starts");
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish within a minute on {url}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "chromium failed on {url}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The `key values…` lines the page wrote into `#sdem-test-result`.
fn test_result(dom: &str) -> BTreeMap<String, Vec<String>> {
    let start = dom
        .find("<pre id=\"sdem-test-result\">")
        .unwrap_or_else(|| panic!("no result element in the DOM:\n{dom}"));
    let body = &dom[start + "<pre id=\"sdem-test-result\">".len()..];
    let body = &body[..body.find("</pre>").unwrap()];
    body.lines()
        .filter_map(|l| {
            let mut words = l.split_whitespace().map(str::to_string);
            Some((words.next()?, words.collect()))
        })
        .collect()
}

fn numbers(v: &[String]) -> Vec<f64> {
    v.iter().map(|x| x.parse().unwrap()).collect()
}

fn near(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

/// Loads the page of `robot` (exported at `exported`) headless with `#test=` set to
/// `q` (joint names and values), checks what the page drew and computed against the
/// numeric reference, and returns the URL.
fn page_matches_the_reference(
    chromium: &Path,
    dir: &Path,
    robot_file: &str,
    exported: &str,
    q: &[(&str, f64)],
    frame: &str,
) -> String {
    let robot_path = example(robot_file);
    let page_name = format!("{robot_file}.html");
    view(&robot_path, exported, dir, &page_name);
    let page = dir.join(&page_name);
    let fragment: Vec<String> = q.iter().map(|(j, x)| format!("{j}:{x}")).collect();
    let url = format!(
        "file://{}#test={}&frame={frame}&drag=120,-40",
        page.display(),
        fragment.join(",")
    );
    let dom = headless(
        chromium,
        &url,
        &["--dump-dom", "--virtual-time-budget=5000"],
        &dir.join(format!("profile-{robot_file}")),
    );
    let result = test_result(&dom);
    assert_eq!(
        result.get("status").map(|s| s.join(" ")).as_deref(),
        Some("ok"),
        "{result:?}"
    );
    let robot = sdem_dynamics::model::load(&robot_path).unwrap();
    let coordinates: Vec<String> = robot
        .independent_joints()
        .iter()
        .map(|&j| robot.joints[j].name.clone())
        .collect();
    let mut expected = vec![0.0; coordinates.len()];
    for (j, x) in q {
        expected[coordinates.iter().position(|c| c == j).unwrap()] = *x;
    }
    let qv = expected.as_slice();
    assert_eq!(
        numbers(&result["q"]),
        expected,
        "the sliders took the values"
    );

    let mut oracle = Oracle::new(&robot).unwrap();
    let pose = oracle.frame_pose(qv, frame).unwrap();
    let drawn = numbers(&result["position"]);
    assert_eq!(drawn.len(), 3);
    for (i, x) in drawn.iter().enumerate() {
        assert!(
            near(*x, pose[(i, 3)], 1e-9),
            "{frame} {i}: {x} vs {}",
            pose[(i, 3)]
        );
    }
    for f in &robot.frames {
        let pose = oracle.frame_pose(qv, &f.name).unwrap();
        let drawn = numbers(&result[&format!("at:{}", f.name)]);
        assert_eq!(drawn.len(), 3);
        for (i, x) in drawn.iter().enumerate() {
            assert!(near(*x, pose[(i, 3)], 1e-9), "{} {i}: {x}", f.name);
        }
        let rotation = numbers(&result[&format!("rotation:{}", f.name)]);
        assert_eq!(rotation.len(), 9);
        for (k, x) in rotation.iter().enumerate() {
            let r = pose[(k / 3, k % 3)];
            assert!((x - r).abs() < 1e-9, "{} R[{k}]: {x} vs {r}", f.name);
        }
    }
    let g = oracle.gravity(qv).unwrap();
    let shown_g = numbers(&result["gravity"]);
    assert_eq!(shown_g.len(), qv.len());
    for (i, x) in shown_g.iter().enumerate() {
        assert!(near(*x, g[i], 1e-9), "g{i}: {x} vs {}", g[i]);
    }
    let e = oracle.mass_matrix(qv).unwrap().symmetric_eigenvalues();
    let cond = e.max() / e.min();
    let shown = numbers(&result["cond"])[0];
    assert!(near(shown, cond, 1e-7), "cond M: {shown} vs {cond}");
    let screen = numbers(&result["screen"]);
    assert!(screen[0] > 0.0 && screen[0] < 760.0 && screen[1] > 0.0 && screen[1] < 600.0);
    assert!(
        dom.contains("this page agrees to a relative"),
        "the self-check ran"
    );
    // Dragging turns the camera (yaw by -0.01 rad per pixel right, pitch by 0.01 per
    // pixel down, from the isometric start) and moves the drawing, not the robot.
    let camera = numbers(&result["camera"]);
    let yaw = -std::f64::consts::FRAC_PI_4 - 1.2;
    let pitch = (1.0f64 / 3.0).sqrt().asin() - 0.4;
    assert!(
        (camera[0] - yaw).abs() < 1e-12 && (camera[1] - pitch).abs() < 1e-12,
        "{camera:?}"
    );
    assert_eq!(numbers(&result["dragged-position"]), drawn);
    let after = numbers(&result["dragged-screen"]);
    assert!((after[0] - screen[0]).abs() + (after[1] - screen[1]).abs() > 1.0);
    url
}

#[test]
fn the_html_page_in_a_browser_moves_the_robot_as_sdem_computes() {
    let chromium = match chromium() {
        Ok(p) => p,
        Err(why) => {
            if std::env::var("CI").as_deref() == Ok("true") {
                panic!("the browser test must run under CI: {why}");
            }
            eprintln!("skipping the browser test: {why}");
            return;
        }
    };
    let dir = scratch("browser");
    let puma: Vec<(String, f64)> = [0.3, -0.7, 0.4, -1.1, 0.9, 2.5]
        .iter()
        .enumerate()
        .map(|(i, x)| (format!("j{}", i + 1), *x))
        .collect();
    let puma: Vec<(&str, f64)> = puma.iter().map(|(j, x)| (j.as_str(), *x)).collect();
    let url =
        page_matches_the_reference(&chromium, &dir, "puma560.toml", "j2=-0.5", &puma, "flange");
    // A prismatic joint and a loop closure (the page draws the open tree).
    page_matches_the_reference(
        &chromium,
        &dir,
        "slider_crank.toml",
        "",
        &[("crank_joint", 0.8), ("rod_joint", -0.3), ("slide", 0.25)],
        "gudgeon",
    );

    // The artifact: a screenshot of the PUMA 560's page at that configuration.
    let shots = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let shot = shots.join("view-puma560.png");
    let _ = std::fs::remove_file(&shot);
    headless(
        &chromium,
        &url,
        &[
            &format!("--screenshot={}", shot.display()),
            "--window-size=1200,800",
            "--virtual-time-budget=5000",
        ],
        &dir.join("profile-shot"),
    );
    let png = std::fs::read(&shot).expect("the screenshot was written");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(
        png.len() > 20_000,
        "a screenshot of {} bytes is blank",
        png.len()
    );
    eprintln!("screenshot: {}", shot.display());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_page_is_self_contained() {
    let dir = scratch("contained");
    let html = view(&example("arm7.urdf"), "", &dir, "arm7.html");
    for outside in [
        "http:",
        "https:",
        "src=",
        "href=",
        "@import",
        "url(",
        "fetch(",
        "XMLHttpRequest",
    ] {
        assert!(
            !html.contains(outside),
            "the page refers outside itself: {outside}"
        );
    }
    assert_eq!(
        html.matches("<script").count(),
        2,
        "the model and the script"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
