//! A full disk: every output a user keeps (a recording, figures, a lesion study's files) is
//! either complete under its name or absent, and the one-line error names the file and says
//! "No space left on device". The disk is a 64 KiB tmpfs mounted for the test, which needs
//! root: without it the test says so and passes, unless SPIKEWALK_REQUIRE_MOUNT=1 (set by
//! `.ci/run`) makes it fail.

#![cfg(target_os = "linux")]

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::support::cli::{arg, genome_file, run_ok, set, spikewalk, stderr_of, tiny_run};
use crate::support::fresh_dir;

/// A small tmpfs, unmounted when dropped.
struct FullDisk {
    mount: PathBuf,
}

impl FullDisk {
    fn mount(dir: &Path) -> Option<Self> {
        let mount = dir.join("disk");
        std::fs::create_dir_all(&mount).unwrap();
        let mounted = Command::new("mount")
            .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
            .arg(&mount)
            .output()
            .is_ok_and(|out| out.status.success());
        if !mounted {
            assert!(
                std::env::var_os("SPIKEWALK_REQUIRE_MOUNT").is_none(),
                "SPIKEWALK_REQUIRE_MOUNT is set but a tmpfs cannot be mounted (not root?)"
            );
            eprintln!("skipped: mounting a tmpfs needs root");
            return None;
        }
        // Filled but for a few blocks: enough to start a file, not to finish one.
        std::fs::write(mount.join("filler"), vec![0u8; 48 * 1024]).unwrap();
        Some(Self { mount })
    }
}

impl Drop for FullDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.mount).status();
    }
}

/// Asserts a refusal naming `path` and the full disk on stderr's last line, and that every
/// file the command left on the disk is complete (the outputs written before the disk
/// filled): none is empty, cut short or a temporary file.
fn assert_no_space(args: &[&str], path: &Path, disk: &FullDisk) {
    let out = spikewalk(args);
    let stderr = stderr_of(&out);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
    let last = stderr.lines().last().unwrap_or_default();
    assert!(
        last.starts_with("error: ")
            && last.contains(&path.display().to_string())
            && last.contains("No space left on device"),
        "{args:?}: {stderr}"
    );
    for file in walk(&disk.mount).into_iter().filter(|p| p.is_file()) {
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        let bytes = std::fs::read(&file).unwrap();
        let complete = match name.rsplit('.').next().unwrap() {
            _ if name == "filler" => true,
            "png" => bytes.starts_with(b"\x89PNG") && bytes.ends_with(b"IEND\xaeB`\x82"),
            "svg" => bytes.ends_with(b"</svg>\n"),
            "csv" | "json" => bytes.ends_with(b"\n"),
            _ => false,
        };
        assert!(
            complete && !name.starts_with('.'),
            "{args:?} left {} ({} bytes), not a complete output",
            file.display(),
            bytes.len()
        );
    }
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(walk(&path));
        }
        out.push(path);
    }
    out
}

#[test]
fn a_full_disk_leaves_no_partial_output_and_says_no_space_left_with_the_path() {
    let dir = fresh_dir("full-disk");
    let genome = genome_file(&dir, 48);
    let Some(disk) = FullDisk::mount(&dir) else {
        return;
    };
    let rrd = disk.mount.join("replay.rrd");
    assert_no_space(
        &["replay", "--genome", &arg(&genome), "--save", &arg(&rrd)],
        &rrd,
        &disk,
    );
    let lesion = disk.mount.join("lesion");
    assert_no_space(
        &["lesion", "--genome", &arg(&genome), "--out", &arg(&lesion)],
        &lesion,
        &disk,
    );
    let run = dir.join("run");
    let run_arg = arg(&run);
    let mut args = tiny_run(&run_arg);
    set(&mut args, "--generations", "2");
    run_ok(&args);
    let figures = disk.mount.join("figures");
    assert_no_space(
        &["plot", &arg(&run), "--out", &arg(&figures)],
        &figures,
        &disk,
    );
    drop(disk);
}
