//! Compiling generated C with the system compiler and running it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use sdem_codegen::backend::c::{self, Options};
use sdem_codegen::backend::{write_files, Precision, Unit};

/// A fresh scratch directory under the target temp dir.
pub fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdem-codegen-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub fn have(compiler: &str) -> bool {
    Command::new(compiler)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// The compilers to test with: `cc` always (required), `clang` if installed.
pub fn compilers() -> Vec<&'static str> {
    assert!(have("cc"), "a C compiler `cc` is required for these tests");
    let mut v = vec!["cc"];
    if have("clang") {
        v.push("clang");
    }
    v
}

/// A harness that reads `k in…` lines and prints function k's outputs.
pub fn harness(unit: &Unit, options: &Options) -> String {
    let sym = c::writer::symbols(unit, options);
    let ty = match options.precision {
        Precision::F64 => "double",
        Precision::F32 => "float",
    };
    let mut s = String::new();
    let _ = writeln!(s, "#include <stdio.h>\n#include \"{}.h\"\n", sym.prefix);
    let _ = writeln!(s, "static {ty} rd(void) {{ double x = 0; if (scanf(\"%lf\", &x) != 1) return 0; return ({ty})x; }}");
    let _ = writeln!(s, "int main(void) {{\n    int k;\n    while (scanf(\"%d\", &k) == 1) {{\n        switch (k) {{");
    for (k, f) in unit.functions.iter().enumerate() {
        let p = &f.program;
        let _ = writeln!(s, "        case {k}: {{");
        for (i, a) in p.inputs.iter().enumerate() {
            let _ = writeln!(s, "            {ty} in{i}[{}]; int i{i}; for (i{i} = 0; i{i} < {}; i{i}++) in{i}[i{i}] = rd();", a.len.max(1), a.len);
        }
        for (j, o) in p.outputs.iter().enumerate() {
            let _ = writeln!(s, "            {ty} out{j}[{}];", o.len().max(1));
        }
        let args: Vec<String> = (0..p.inputs.len())
            .map(|i| format!("in{i}"))
            .chain((0..p.outputs.len()).map(|j| format!("out{j}")))
            .collect();
        let _ = writeln!(s, "            {}({});", sym.functions[k], args.join(", "));
        for (j, o) in p.outputs.iter().enumerate() {
            let _ = writeln!(s, "            {{ int e; for (e = 0; e < {}; e++) printf(\"%.17g \", (double)out{j}[e]); }}", o.len());
        }
        let _ = writeln!(
            s,
            "            printf(\"\\n\");\n            break;\n        }}"
        );
    }
    let _ = writeln!(
        s,
        "        default: return 1;\n        }}\n    }}\n    return 0;\n}}"
    );
    s
}

/// Writes the unit and a harness into `dir`, compiles with `compiler` and strict flags.
pub fn build(dir: &Path, unit: &Unit, options: &Options, compiler: &str) -> PathBuf {
    build_with(dir, unit, options, compiler, &[])
}

/// [`build`] with `extra` compiler flags (such as `-DFP_FAST_FMA`, which makes the
/// generated multiply-adds `fma` calls on any machine).
pub fn build_with(
    dir: &Path,
    unit: &Unit,
    options: &Options,
    compiler: &str,
    extra: &[&str],
) -> PathBuf {
    let files = c::write(unit, options).unwrap();
    write_files(dir, &files).unwrap();
    std::fs::write(dir.join("harness.c"), harness(unit, options)).unwrap();
    let exe = dir.join(format!("run-{compiler}{}", extra.concat()));
    let sym = c::writer::symbols(unit, options);
    let out = Command::new(compiler)
        .args([
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-O2",
        ])
        .args(extra)
        .arg("-o")
        .arg(&exe)
        .arg(dir.join("harness.c"))
        .arg(dir.join(format!("{}.c", sym.prefix)))
        .arg("-lm")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{compiler} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    exe
}

/// Runs the harness on `calls` (function index, input arrays); returns each call's outputs.
pub fn run(exe: &Path, calls: &[(usize, Vec<Vec<f64>>)]) -> Vec<Vec<f64>> {
    use std::io::Write;
    let mut input = String::new();
    for (k, arrays) in calls {
        let _ = write!(input, "{k}");
        for a in arrays {
            for x in a {
                let _ = write!(input, " {x:e}");
            }
        }
        input.push('\n');
    }
    let mut child = Command::new(exe)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect()
}
