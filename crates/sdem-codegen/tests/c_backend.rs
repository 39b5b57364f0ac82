//! Generated C compiles with strict flags (cc, and clang if present) and computes
//! what the polynomials say (with batched or libm sine and cosine, with products
//! and sums separate or fused); names from the input cannot inject anything.

mod common;

use common::cc::{build, build_with, compilers, run, scratch};
use common::{random_case, random_inputs, reference, Rng};
use sdem_codegen::backend::c::{self, Options};
use sdem_codegen::backend::{
    write_files, JointKind, Precision, Trig, Unit, UnitFunction, UnitJoint,
};
use sdem_codegen::function::{Function, Input, Output, Source, VarMap};
use sdem_codegen::passes::{OptLevel, Pipeline};
use sdem_poly::{Poly, Var};

fn unit_of(name: &str, joints: &[&str], programs: Vec<sdem_codegen::Program>) -> Unit {
    Unit {
        robot: name.into(),
        joints: joints
            .iter()
            .map(|j| UnitJoint {
                name: (*j).into(),
                kind: JointKind::Revolute,
            })
            .collect(),
        functions: programs
            .into_iter()
            .map(|program| UnitFunction {
                program,
                summary: "test function".into(),
            })
            .collect(),
    }
}

#[test]
fn generated_c_matches_the_polynomials() {
    let cases: Vec<_> = (0..3u64).map(|seed| random_case(seed, 4, 14)).collect();
    let mut programs = Vec::new();
    for (seed, case) in cases.iter().enumerate() {
        let sop = case.f.to_sop(&case.vars).unwrap();
        for level in [OptLevel::O0, OptLevel::O2] {
            let (mut p, _) = Pipeline::new(level).run(&sop).unwrap();
            p.name = format!("case{seed}_{level:?}");
            programs.push(p);
        }
    }
    let unit = unit_of("random", &["a", "b", "c", "d"], programs);
    let mut rng = Rng(77);
    let states: Vec<Vec<Vec<f64>>> = (0..30).map(|_| random_inputs(&mut rng, 4)).collect();
    let calls: Vec<(usize, Vec<Vec<f64>>)> = states
        .iter()
        .flat_map(|s| (0..unit.functions.len()).map(move |k| (k, s.clone())))
        .collect();
    let fma: &[&str] = &["-DFP_FAST_FMA"];
    for (precision, trig, flags, tol) in [
        (Precision::F64, Trig::Inline, &[][..], 1e-9),
        (Precision::F64, Trig::Inline, fma, 1e-9),
        (Precision::F64, Trig::Libm, &[][..], 1e-9),
        (Precision::F32, Trig::Inline, &[][..], 1e-4),
    ] {
        let options = Options {
            precision,
            prefix: None,
            trig,
        };
        for compiler in compilers() {
            let dir = scratch(&format!("rand-{precision:?}-{trig:?}-{compiler}"));
            let exe = build_with(&dir, &unit, &options, compiler, flags);
            let got = run(&exe, &calls);
            assert_eq!(got.len(), calls.len());
            for ((k, input), out) in calls.iter().zip(&got) {
                let want: Vec<f64> = reference(&cases[k / 2], input).concat();
                assert_eq!(out.len(), want.len());
                for (a, b) in out.iter().zip(&want) {
                    assert!(
                        (a - b).abs() <= tol * (1.0 + b.abs()),
                        "function {k} ({precision:?}, {trig:?}, {compiler} {flags:?}): {a} vs {b}"
                    );
                }
            }
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
}

/// A function `y = [2 q0 + c(q1)]` over arrays whose names are hostile.
fn hostile_unit() -> Unit {
    let mut vars = VarMap::new();
    vars.insert(Var::Plain(0), Source::value("q", 0));
    vars.insert(Var::Cos(1), Source::cos("q", 1));
    let f = Function {
        name: "x*/ system(\"rm -rf /\"); /*".into(),
        inputs: vec![Input::new("q", 3)],
        outputs: vec![Output::vector(
            "int",
            vec![Poly::plain(0) * 2.0 + Poly::cos(1)],
        )],
        solve: None,
    };
    let (p1, _) = Pipeline::default().run(&f.to_sop(&vars).unwrap()).unwrap();
    let mut p2 = p1.clone();
    p2.name = "double".into();
    let mut p3 = p1.clone();
    p3.name = "__x".into();
    let mut p4 = p1.clone();
    p4.name = "x*/ system(\"rm -rf /\"); /*".into(); // a collision
    let mut p5 = p1.clone();
    p5.name = "Gelenk ä 关节".into();
    Unit {
        robot: "x*/ system(\"rm -rf /\"); /*".into(),
        joints: [
            "x*/ system(\"rm -rf /\"); /*",
            "line\nbreak\\ \"q\" ??/",
            "Gelenk ä 关节",
        ]
        .iter()
        .map(|j| UnitJoint {
            name: (*j).into(),
            kind: JointKind::Revolute,
        })
        .collect(),
        functions: [p1, p2, p3, p4, p5]
            .into_iter()
            .map(|program| UnitFunction {
                program,
                summary: "a summary with */ inside".into(),
            })
            .collect(),
    }
}

#[test]
fn hostile_names_are_harmless() {
    let unit = hostile_unit();
    for prefix in [None, Some("int".to_string()), Some("tool".to_string())] {
        let options = Options {
            precision: Precision::F64,
            prefix,
            ..Options::default()
        };
        let files = c::write(&unit, &options).unwrap();
        for f in &files {
            assert!(f.content.starts_with("/* @generated by sdem */\n"));
            // Outside comments and string literals nothing of the names survives.
            let code = code_only(&f.content);
            assert!(!code.contains("system("), "{}", f.name);
            assert!(!code.contains("rm -rf"), "{}", f.name);
            // Comments hold generated text only: the hostile text never appears in one.
            assert!(
                !comments_only(&f.content).contains("system(\"rm"),
                "{}",
                f.name
            );
            assert!(f.content.is_ascii());
        }
        let sym = c::writer::symbols(&unit, &options);
        let mut all = sym.functions.clone();
        all.sort();
        all.dedup();
        assert_eq!(all.len(), sym.functions.len(), "function names collide");
        for name in sym.functions.iter().chain([&sym.prefix, &sym.dof]) {
            assert!(!c::keywords::is_reserved(name), "{name}");
            assert!(name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'));
        }
        // It compiles strictly, computes, and the name table holds the exact names.
        for compiler in compilers() {
            let dir = scratch(&format!("hostile-{compiler}-{}", sym.prefix));
            let exe = build(&dir, &unit, &options, compiler);
            let got = run(&exe, &[(3, vec![vec![0.5, 0.25, 9.0]])]);
            assert!((got[0][0] - (1.0 + 0.25f64.cos())).abs() < 1e-15);
            let names = names_via_c(&dir, &sym, compiler);
            let want: Vec<&str> = unit.joints.iter().map(|j| j.name.as_str()).collect();
            assert_eq!(names, want);
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
}

/// Splits C text into (code, comments), dropping string literal contents.
fn split_c(text: &str) -> (String, String) {
    let (mut code, mut comments) = (String::new(), String::new());
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
            let end = text[i + 2..]
                .find("*/")
                .map(|e| i + 2 + e + 2)
                .unwrap_or(b.len());
            comments.push_str(&text[i..end]);
            code.push(' ');
            i = end;
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            code.push_str("\"\"");
            i += 1;
        } else {
            code.push(b[i] as char);
            i += 1;
        }
    }
    (code, comments)
}

fn code_only(text: &str) -> String {
    split_c(text).0
}

fn comments_only(text: &str) -> String {
    split_c(text).1
}

/// Prints the joint-name table from C, hex-encoded, and decodes it.
fn names_via_c(dir: &std::path::Path, sym: &c::writer::Symbols, compiler: &str) -> Vec<String> {
    let src = format!(
        "#include <stdio.h>\n#include \"{p}.h\"\nint main(void) {{ int i; const unsigned char *s;\n\
         for (i = 0; i < {dof}; i++) {{ for (s = (const unsigned char *){names}[i]; *s; s++) printf(\"%02x\", *s); printf(\"\\n\"); }}\n\
         return 0; }}\n",
        p = sym.prefix,
        dof = sym.dof,
        names = sym.names
    );
    std::fs::write(dir.join("names.c"), src).unwrap();
    let exe = dir.join("names");
    let st = std::process::Command::new(compiler)
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-o"])
        .arg(&exe)
        .arg(dir.join("names.c"))
        .arg(dir.join(format!("{}.c", sym.prefix)))
        .arg("-lm")
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let out = std::process::Command::new(&exe).output().unwrap();
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| {
            let bytes: Vec<u8> = (0..l.len() / 2)
                .map(|i| u8::from_str_radix(&l[2 * i..2 * i + 2], 16).unwrap())
                .collect();
            String::from_utf8(bytes).unwrap()
        })
        .collect()
}

#[test]
fn output_is_deterministic_and_written_atomically() {
    let unit = hostile_unit();
    let options = Options::default();
    let a = c::write(&unit, &options).unwrap();
    let b = c::write(&hostile_unit(), &options).unwrap();
    assert_eq!(a, b);
    let dir = scratch("atomic");
    write_files(&dir, &a).unwrap();
    let path = dir.join(&a[0].name);
    let before = std::fs::metadata(&path).unwrap().modified().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(20));
    write_files(&dir, &a).unwrap();
    assert_eq!(
        std::fs::metadata(&path).unwrap().modified().unwrap(),
        before,
        "unchanged files are not rewritten"
    );
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn namer_mangles_and_uniquifies() {
    use sdem_codegen::backend::namer::Namer;
    assert_eq!(Namer::mangle("shoulder pan-1"), "shoulder_pan_1");
    assert_eq!(Namer::mangle("2nd"), "n2nd");
    assert_eq!(Namer::mangle("__init__"), "init");
    assert_eq!(Namer::mangle(""), "unnamed");
    assert_eq!(Namer::mangle("ä"), "u_e4".replace("u_", "u"));
    let mut n = Namer::new(c::keywords::is_reserved);
    assert_eq!(n.call("int"), "r_int");
    assert_eq!(n.call("x"), "x");
    assert_eq!(n.call("x"), "x_2");
    assert_eq!(n.call("strange"), "r_strange");
    assert_eq!(n.call("sinf"), "r_sinf");
    assert_eq!(n.call("size_t"), "r_size_t_2");
}
