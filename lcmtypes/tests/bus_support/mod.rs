//! Shared by the bus and recorder tests: a hand-written test message type
//! (`chairlift_test.probe_t`, defined in tests/python/probe_t.lcm and encoded the
//! way lcm-gen encodes it), the network-namespace re-run, and Python helpers.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

use lcmtypes::{DecodeError, Message};

/// `chairlift_test.probe_t` — see tests/python/probe_t.lcm.
#[derive(Debug, Clone, PartialEq)]
pub struct Probe {
    pub utime: i64,
    pub seq: i32,
    pub fixed: [f64; 3],
    pub samples: Vec<f32>,
    pub label: String,
    pub flag: bool,
}

pub const PROBE_LCM: &str = include_str!("../python/probe_t.lcm");

impl Probe {
    /// A deterministic message; every value is exact in binary floating point.
    pub fn sample(seq: i32) -> Self {
        Probe {
            utime: 1_700_000_000_000_000 + i64::from(seq),
            seq,
            fixed: [0.5, -1.25, 1e300],
            samples: (0..seq.rem_euclid(5)).map(|i| i as f32 * 0.25 - 1.0).collect(),
            label: format!("probe #{seq} \u{e9}"),
            flag: seq % 2 == 1,
        }
    }

    /// The fields as JSON, the way tests/python/bus_peer.py prints a decoded message.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "utime": self.utime, "seq": self.seq, "fixed": self.fixed,
            "n": self.samples.len(), "samples": self.samples,
            "label": self.label, "flag": self.flag,
        })
    }
}

fn err(field: &str, problem: impl Into<String>) -> DecodeError {
    DecodeError { type_name: Probe::NAME, field: field.to_string(), problem: problem.into() }
}

struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, field: &str) -> Result<&'a [u8], DecodeError> {
        if self.0.len() < n {
            return Err(err(field, format!("needs {n} bytes, {} left", self.0.len())));
        }
        let (head, tail) = self.0.split_at(n);
        self.0 = tail;
        Ok(head)
    }
    fn arr<const N: usize>(&mut self, field: &str) -> Result<[u8; N], DecodeError> {
        Ok(self.take(N, field)?.try_into().expect("length checked"))
    }
}

impl Message for Probe {
    const FINGERPRINT: u64 = 0xc269_e552_b816_8661;
    const NAME: &'static str = "chairlift_test.probe_t";

    fn encode(&self) -> Vec<u8> {
        let mut b = Vec::new();
        b.extend(Self::FINGERPRINT.to_be_bytes());
        b.extend(self.utime.to_be_bytes());
        b.extend(self.seq.to_be_bytes());
        for v in self.fixed {
            b.extend(v.to_be_bytes());
        }
        b.extend((self.samples.len() as i32).to_be_bytes());
        for v in &self.samples {
            b.extend(v.to_be_bytes());
        }
        b.extend((self.label.len() as i32 + 1).to_be_bytes());
        b.extend(self.label.as_bytes());
        b.push(0);
        b.push(u8::from(self.flag));
        b
    }

    fn decode(buf: &[u8]) -> Result<Self, DecodeError> {
        let mut r = Reader(buf);
        let fp = u64::from_be_bytes(r.arr("fingerprint")?);
        if fp != Self::FINGERPRINT {
            return Err(err("fingerprint", format!("{fp:#018x}, expected {:#018x}", Self::FINGERPRINT)));
        }
        let utime = i64::from_be_bytes(r.arr("utime")?);
        let seq = i32::from_be_bytes(r.arr("seq")?);
        let mut fixed = [0.0; 3];
        for v in &mut fixed {
            *v = f64::from_be_bytes(r.arr("fixed")?);
        }
        let n = i32::from_be_bytes(r.arr("n")?);
        if n < 0 || n as usize > r.0.len() / 4 {
            return Err(err("n", format!("count {n} does not fit the {} bytes left", r.0.len())));
        }
        let samples = (0..n).map(|_| r.arr("samples").map(f32::from_be_bytes)).collect::<Result<_, _>>()?;
        let len = i32::from_be_bytes(r.arr("label")?);
        if len < 1 {
            return Err(err("label", format!("length {len}")));
        }
        let bytes = r.take(len as usize, "label")?;
        let (nul, text) = bytes.split_last().expect("len >= 1");
        if *nul != 0 {
            return Err(err("label", "not NUL-terminated"));
        }
        let label = String::from_utf8(text.to_vec()).map_err(|_| err("label", "not UTF-8"))?;
        let flag = match r.arr::<1>("flag")?[0] {
            0 => false,
            1 => true,
            v => return Err(err("flag", format!("boolean byte {v}"))),
        };
        Ok(Probe { utime, seq, fixed, samples, label, flag })
    }
}

pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("crate inside the workspace").to_path_buf()
}

pub fn python_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python")
}

/// How long a bus test re-run inside the namespace may take before it is killed.
pub const NETNS_TEST_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(120);

/// Runs the body of a UDP-multicast test only inside `scripts/netns-run`.
///
/// Inside the namespace (`CHAIRLIFT_NETNS=1`) returns true: run the test body.
/// Outside, re-runs this very test (same binary, exact name) under
/// `scripts/netns-run`, asserts that exactly this one test passed there, and
/// returns false: the caller returns at once.
pub fn run_in_netns(test_name: &str) -> bool {
    if std::env::var("CHAIRLIFT_NETNS").as_deref() == Ok("1") {
        return true;
    }
    let exe = std::env::current_exe().expect("path of the test binary");
    let script = repo_root().join("scripts/netns-run");
    let mut child = Command::new(&script)
        .arg(&exe)
        .args([test_name, "--exact", "--nocapture", "--test-threads=1"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", script.display()));
    let drain = |r: Option<Box<dyn std::io::Read + Send>>| {
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            if let Some(mut r) = r {
                let _ = r.read_to_end(&mut buf);
            }
            String::from_utf8_lossy(&buf).into_owned()
        })
    };
    let out_t = drain(child.stdout.take().map(|r| Box::new(r) as _));
    let err_t = drain(child.stderr.take().map(|r| Box::new(r) as _));
    // A safety net: a bus test that hangs fails instead of blocking the suite.
    let deadline = std::time::Instant::now() + NETNS_TEST_TIMEOUT;
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break Some(status);
        }
        if std::time::Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    let (stdout, stderr) = (out_t.join().unwrap(), err_t.join().unwrap());
    let Some(status) = status else {
        panic!("{test_name} inside scripts/netns-run did not finish in {NETNS_TEST_TIMEOUT:?}; killed\n--- stdout\n{stdout}\n--- stderr\n{stderr}");
    };
    assert!(
        status.success() && stdout.contains("1 passed"),
        "{test_name} inside scripts/netns-run failed ({status}):\n--- stdout\n{stdout}\n--- stderr\n{stderr}"
    );
    eprint!("{stderr}");
    false
}

/// The test venv's Python (`$CHAIRLIFT_PYTHON`, else `.venv/bin/python` at the repo root).
pub fn python() -> PathBuf {
    let p = std::env::var_os("CHAIRLIFT_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo_root().join(".venv/bin/python"));
    assert!(
        p.exists(),
        "Python test venv not found at {} — run scripts/setup.sh (or set CHAIRLIFT_PYTHON)",
        p.display()
    );
    p
}

/// Generates Python bindings for `lcm_files` with Debian's lcm-gen into `out`.
pub fn lcm_gen_python(lcm_files: &[PathBuf], out: &Path) {
    let status = Command::new("lcm-gen")
        .arg("-p")
        .arg("--ppath")
        .arg(out)
        .args(lcm_files)
        .status()
        .expect("lcm-gen (Debian liblcm-bin) must be installed");
    assert!(status.success(), "lcm-gen -p failed on {lcm_files:?}");
}

pub fn probe_lcm_path() -> PathBuf {
    python_dir().join("probe_t.lcm")
}

/// A udpm URL (ttl=0) with a port of its own for the test `name`, so tests that
/// run in parallel inside one namespace (`scripts/netns-run cargo test`) never
/// hear each other.
pub fn test_url(name: &str) -> String {
    // FNV-1a: stable across runs and Rust versions.
    let h = name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x1000_0000_01b3));
    format!("udpm://239.255.76.67:{}?ttl=0", 20_000 + h % 20_000)
}
