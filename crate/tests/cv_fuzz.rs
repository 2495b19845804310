#![cfg(not(target_arch = "wasm32"))]
//! `railopt cv` on seeded random channel files: mutations of a valid 12 s recording (cells
//! replaced by NaN, ±inf, huge numbers, garbage; ragged rows; deleted, duplicated or
//! swapped lines; a byte order mark; CRLF; a 200 kB line; a cut at a random byte) and pure
//! random bytes. Every case ends with exit 0 and a CV table, or exit 2 and an `error:` that
//! names the file and, when the fault is in a line, the line; never a panic. 240 cases by
//! default, `RAILOPT_CV_FUZZ=N` for N.

use std::process::Command;

use railopt::homologation::Settings;
use railopt::recording::{Channel, Recording};
use railopt::track::Zone;

/// A valid recording with the paper's channels: 4 s tangent, 4 s curve, 4 s tangent.
fn base_csv() -> String {
    let rate = 200.0;
    let n = 2400;
    let t: Vec<f64> = (0..n).map(|k| k as f64 / rate).collect();
    let s: Vec<f64> = t.iter().map(|t| 30.0 * t).collect();
    let zone = (0..n)
        .map(|k| {
            if (800..1600).contains(&k) {
                Zone::Curve
            } else {
                Zone::Tangent
            }
        })
        .collect();
    let channels = Settings::paper_table3()
        .required_channels()
        .into_iter()
        .enumerate()
        .map(|(c, name)| Channel {
            name,
            values: (0..n)
                .map(|k| ((k * (c + 3)) as f64 * 0.37).sin() * (1.0 + c as f64))
                .collect(),
        })
        .collect();
    Recording::new(rate, s, t, zone, channels)
        .expect("base recording")
        .to_csv_string()
}

struct Random(u64);
impl Random {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const CELLS: [&str; 12] = [
    "NaN",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e309",
    "",
    "abc",
    "0x10",
    "1,5",
    "\"3\"",
    "99999999999999999999999999999999999999999999999",
];

const EXTREMES: [&str; 6] = [
    "1e308",
    "-1.7976931348623157e308",
    "5e-324",
    "-0",
    "1e-300",
    "12345678901234567890",
];

fn mutate(base: &str, random: &mut Random) -> Vec<u8> {
    let mut lines: Vec<String> = base.lines().map(str::to_string).collect();
    let data_start = lines.iter().position(|l| l.starts_with("s,")).unwrap_or(0) + 1;
    let pick = |random: &mut Random, lines: &Vec<String>| {
        data_start + random.below(lines.len().saturating_sub(data_start))
    };
    for _ in 0..1 + random.below(3) {
        match random.below(12) {
            10 | 11 => {
                // A finite extreme in a channel: the file stays valid, the numbers do not.
                for _ in 0..1 + random.below(20) {
                    let row = pick(random, &lines);
                    if let Some(line) = lines.get_mut(row) {
                        let mut cells: Vec<String> = line.split(',').map(str::to_string).collect();
                        if cells.len() > 3 {
                            let column = 3 + random.below(cells.len() - 3);
                            cells[column] = EXTREMES[random.below(EXTREMES.len())].to_string();
                            *line = cells.join(",");
                        }
                    }
                }
            }
            0 | 1 => {
                let row = pick(random, &lines);
                if let Some(line) = lines.get_mut(row) {
                    let mut cells: Vec<String> = line.split(',').map(str::to_string).collect();
                    let column = random.below(cells.len());
                    cells[column] = CELLS[random.below(CELLS.len())].to_string();
                    *line = cells.join(",");
                }
            }
            2 => {
                let row = pick(random, &lines);
                if let Some(line) = lines.get_mut(row) {
                    if random.below(2) == 0 {
                        line.push_str(",1");
                    } else if let Some(cut) = line.rfind(',') {
                        line.truncate(cut);
                    }
                }
            }
            3 => {
                let row = pick(random, &lines);
                if row < lines.len() {
                    lines.remove(row);
                }
            }
            4 => {
                let row = pick(random, &lines);
                if row < lines.len() {
                    let copy = lines[row].clone();
                    lines.insert(row, copy);
                }
            }
            5 => {
                let (a, b) = (pick(random, &lines), pick(random, &lines));
                if a < lines.len() && b < lines.len() {
                    lines.swap(a, b);
                }
            }
            6 => {
                let row = random.below(lines.len());
                lines[row] = "9".repeat(200_000);
            }
            7 => lines.truncate(random.below(lines.len() + 1)),
            8 => {
                let keep = random.below(lines.len()).max(1);
                lines.truncate(keep.min(data_start + 1));
            }
            _ => {
                let row = random.below(data_start);
                lines[row] = lines[row].replace(',', ";");
            }
        }
    }
    let separator = if random.below(5) == 0 { "\r\n" } else { "\n" };
    let mut bytes = Vec::new();
    if random.below(6) == 0 {
        bytes.extend_from_slice("\u{feff}".as_bytes());
    }
    bytes.extend_from_slice(lines.join(separator).as_bytes());
    if random.below(4) == 0 {
        bytes.truncate(random.below(bytes.len() + 1));
    }
    bytes
}

#[test]
fn random_channel_files_never_panic_and_errors_name_the_file() {
    let cases: usize = std::env::var("RAILOPT_CV_FUZZ")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(240);
    let dir = std::env::temp_dir().join(format!("railopt-cv-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let base = base_csv();
    let mut random = Random(0x5851_F42D_4C95_7F2D);
    let (mut passed, mut refused) = (0, 0);
    let mut with_line = 0;
    for case in 0..cases {
        let bytes = match case {
            0 => base.clone().into_bytes(),
            1 => Vec::new(),
            _ if case % 8 == 7 => (0..random.below(5000))
                .map(|_| random.next() as u8)
                .collect(),
            _ => mutate(&base, &mut random),
        };
        let path = dir.join(format!("case{case}.csv"));
        std::fs::write(&path, &bytes).expect("write case");
        let output = Command::new(env!("CARGO_BIN_EXE_railopt"))
            .args(["cv", path.to_str().unwrap(), "--json"])
            .output()
            .expect("railopt runs");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(
            !stderr.contains("panicked"),
            "case {case} panicked: {stderr}"
        );
        match output.status.code() {
            Some(0) => {
                let json: serde_json::Value = serde_json::from_slice(&output.stdout)
                    .unwrap_or_else(|e| panic!("case {case}: stdout is not JSON ({e})"));
                assert!(
                    json.get("rows").is_some(),
                    "case {case}: no CV rows: {json}"
                );
                passed += 1;
            }
            Some(2) => {
                assert!(
                    stderr.starts_with("error: ") && stderr.contains(path.to_str().unwrap()),
                    "case {case}: the error does not name the file: {stderr}"
                );
                if stderr.contains("line ") {
                    with_line += 1;
                }
                refused += 1;
            }
            other => panic!("case {case}: exit {other:?}, stderr {stderr}"),
        }
        if case == 0 {
            assert_eq!(
                output.status.code(),
                Some(0),
                "the valid base file: {stderr}"
            );
        }
        let _ = std::fs::remove_file(&path);
    }
    eprintln!(
        "cv fuzz: {cases} cases, {passed} CV tables, {refused} refused ({with_line} naming a line)"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
