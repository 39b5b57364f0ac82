//! The `sdem` binary needs no shared library beyond the C runtime: its ELF `DT_NEEDED`
//! entries (read here from the file, no tool needed) name only libc, libm, libgcc_s and
//! the dynamic loader. A system BLAS (libopenblas, libgfortran) linked by default would
//! make `cargo install` fail on machines without it (the `openblas` feature does link
//! one, by request).
#![cfg(all(
    target_os = "linux",
    target_pointer_width = "64",
    target_endian = "little",
    not(feature = "openblas")
))]

/// Shared libraries every Rust binary on glibc may need. libpthread, libdl, librt and
/// libutil are parts of glibc that older versions ship as separate files.
const C_RUNTIME: [&str; 8] = [
    "libc.so",
    "libm.so",
    "libgcc_s.so",
    "ld-linux",
    "libpthread.so",
    "libdl.so",
    "librt.so",
    "libutil.so",
];

fn u16_at(bytes: &[u8], at: usize) -> usize {
    u16::from_le_bytes(bytes[at..at + 2].try_into().unwrap()) as usize
}

fn u32_at(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap())
}

fn u64_at(bytes: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap())
}

/// The `DT_NEEDED` names of a 64-bit little-endian ELF file.
fn needed_libraries(bytes: &[u8]) -> Vec<String> {
    assert_eq!(&bytes[..4], b"\x7fELF", "not an ELF file");
    assert_eq!((bytes[4], bytes[5]), (2, 1), "not 64-bit little-endian");
    let (ph_offset, ph_size, ph_count) = (
        u64_at(bytes, 0x20) as usize,
        u16_at(bytes, 0x36),
        u16_at(bytes, 0x38),
    );
    // (type, file offset, virtual address, file size) of each program header.
    let segments: Vec<(u32, u64, u64, u64)> = (0..ph_count)
        .map(|i| {
            let h = ph_offset + i * ph_size;
            (
                u32_at(bytes, h),
                u64_at(bytes, h + 8),
                u64_at(bytes, h + 16),
                u64_at(bytes, h + 32),
            )
        })
        .collect();
    const LOAD: u32 = 1;
    const DYNAMIC: u32 = 2;
    let Some(&(_, dyn_offset, _, dyn_size)) = segments.iter().find(|s| s.0 == DYNAMIC) else {
        return Vec::new(); // statically linked
    };
    let entries: Vec<(u64, u64)> = (0..dyn_size as usize / 16)
        .map(|i| {
            let e = dyn_offset as usize + 16 * i;
            (u64_at(bytes, e), u64_at(bytes, e + 8))
        })
        .take_while(|&(tag, _)| tag != 0)
        .collect();
    const NEEDED: u64 = 1;
    const STRTAB: u64 = 5;
    let strtab_address = entries.iter().find(|e| e.0 == STRTAB).expect("DT_STRTAB").1;
    let strtab = segments
        .iter()
        .filter(|s| s.0 == LOAD && s.2 <= strtab_address && strtab_address < s.2 + s.3)
        .map(|s| (strtab_address - s.2 + s.1) as usize)
        .next()
        .expect("the string table lies in a loaded segment");
    entries
        .iter()
        .filter(|e| e.0 == NEEDED)
        .map(|&(_, name)| {
            let start = strtab + name as usize;
            let end = start
                + bytes[start..]
                    .iter()
                    .position(|&b| b == 0)
                    .expect("a terminated name");
            String::from_utf8_lossy(&bytes[start..end]).into_owned()
        })
        .collect()
}

#[test]
fn sdem_needs_only_the_c_runtime() {
    let path = env!("CARGO_BIN_EXE_sdem");
    let bytes = std::fs::read(path).expect("read the sdem binary");
    let needed = needed_libraries(&bytes);
    assert!(
        needed.iter().any(|n| n.starts_with("libc.so")),
        "{path} should need libc: {needed:?}"
    );
    let others: Vec<&String> = needed
        .iter()
        .filter(|n| !C_RUNTIME.iter().any(|c| n.starts_with(c)))
        .collect();
    assert!(
        others.is_empty(),
        "{path} needs shared libraries beyond the C runtime: {others:?}"
    );
}
