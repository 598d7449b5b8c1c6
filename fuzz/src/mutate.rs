//! Mutators: byte-level (bit flips, interesting bytes, truncations, splices, repeats) and
//! structured (TOML keys and values, CSV cells, rows and columns, `.npy` headers), all driven
//! by one ChaCha stream so a run is reproducible from its seed.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Numbers at the edges: zeros, signs, extremes, subnormals, non-finite, huge integers,
/// spellings the parsers may or may not take.
pub const EXTREMES: &[&str] = &[
    "0",
    "-0",
    "0.0",
    "-0.0",
    "1",
    "-1",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e309",
    "5e-324",
    "1e-300",
    "-1e-300",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "+inf",
    "1e12",
    "1e9",
    "1e6",
    "1e-9",
    "2.2250738585072014e-308",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551616",
    "2305843009213693952",
    "1e15",
    "0.5",
    "3",
    "100",
    "1_000",
    "0x10",
    "1e",
    ".",
    "-",
    "",
    " ",
    "\"1\"",
    "true",
];

/// Strings for enum keys and cells.
pub const WORDS: &[&str] = &[
    "\"\"",
    "\"hermite\"",
    "\"foh\"",
    "\"linear\"",
    "\"unilateral\"",
    "\"total\"",
    "\"dynamic\"",
    "\"A\"",
    "\"H\"",
    "\"Z\"",
    "\"half\"",
    "\"repeated\"",
    "\"discard\"",
    "\"goodman\"",
    "\"fkm\"",
    "\"two-slope\"",
    "\"haibach\"",
    "\"paper-eq4\"",
    "\"isotropic\"",
    "\"exponential\"",
    "\"/nonexistent.csv\"",
    "\"/dev/zero\"",
    "\"/\"",
    "[]",
    "{}",
    "[1, 2]",
    "{ a = 1 }",
    "1979-05-27T07:32:00Z",
];

/// Bytes that matter to text parsers.
const INTERESTING_BYTES: &[u8] =
    b"\0\n\r\t ,.;=#[]{}\"'\\-+eE0123456789\x7f\xff\xc3\xa9\xef\xbb\xbf";

/// Picks an element.
pub fn pick<'a, T>(rng: &mut ChaCha8Rng, xs: &'a [T]) -> &'a T {
    &xs[rng.random_range(0..xs.len())]
}

/// A number: an extreme, a scaled value or a random double.
pub fn number(rng: &mut ChaCha8Rng, current: Option<f64>) -> String {
    match rng.random_range(0..8) {
        0 | 1 => pick(rng, EXTREMES).to_string(),
        6 | 7 => {
            // a plausible neighbour: the value scaled by 0.5-2
            let v = current.unwrap_or(1.0);
            format!("{}", v * rng.random_range(0.5..2.0))
        }
        2 => {
            let v = current.unwrap_or(1.0);
            let k: i32 = rng.random_range(-12..=12);
            format!("{:e}", v * 10f64.powi(k))
        }
        3 => {
            let v = current.unwrap_or(1.0);
            format!("{}", v * rng.random_range(-2.0..2.0))
        }
        4 => format!("{:e}", f64::from_bits(rng.random::<u64>())),
        _ => format!("{}", rng.random_range(-1000i64..100000)),
    }
}

/// Byte-level mutation of `data`; `other` is another corpus entry for splices.
pub fn bytes(rng: &mut ChaCha8Rng, data: &mut Vec<u8>, other: &[u8], max_len: usize) {
    match rng.random_range(0..10) {
        0 => {
            // bit flip
            if !data.is_empty() {
                let i = rng.random_range(0..data.len());
                data[i] ^= 1 << rng.random_range(0..8);
            }
        }
        1 => {
            // interesting byte
            if !data.is_empty() {
                let i = rng.random_range(0..data.len());
                data[i] = *pick(rng, INTERESTING_BYTES);
            }
        }
        2 => {
            // insert bytes
            let i = rng.random_range(0..=data.len());
            let n = rng.random_range(1..8);
            let ins: Vec<u8> = (0..n).map(|_| *pick(rng, INTERESTING_BYTES)).collect();
            data.splice(i..i, ins);
        }
        3 => {
            // truncate
            let n = rng.random_range(0..=data.len());
            data.truncate(n);
        }
        4 => {
            // delete a chunk
            if !data.is_empty() {
                let a = rng.random_range(0..data.len());
                let b = (a + rng.random_range(1..64)).min(data.len());
                data.drain(a..b);
            }
        }
        5 => {
            // splice with another entry
            if !other.is_empty() {
                let a = rng.random_range(0..=data.len());
                let b = rng.random_range(0..other.len());
                let e = (b + rng.random_range(1..256)).min(other.len());
                data.truncate(a);
                data.extend_from_slice(&other[b..e]);
            }
        }
        6 => {
            // repeat a chunk (long lines, many rows)
            if !data.is_empty() {
                let a = rng.random_range(0..data.len());
                let b = (a + rng.random_range(1..32)).min(data.len());
                let chunk = data[a..b].to_vec();
                let times = rng.random_range(2..200);
                let mut ins = Vec::with_capacity(chunk.len() * times);
                for _ in 0..times {
                    ins.extend_from_slice(&chunk);
                }
                data.splice(b..b, ins);
            }
        }
        7 => {
            // random byte
            if !data.is_empty() {
                let i = rng.random_range(0..data.len());
                data[i] = rng.random::<u8>();
            }
        }
        8 => {
            // Latin-1 / non-UTF-8 or BOM at the start
            const INS: [&[u8]; 4] = [b"\xef\xbb\xbf", b"\xe9", b"\xff\xfe", b"\x00"];
            let ins: &[u8] = INS[rng.random_range(0..INS.len())];
            let i = if rng.random_bool(0.5) {
                0
            } else {
                rng.random_range(0..=data.len())
            };
            data.splice(i..i, ins.iter().copied());
        }
        _ => {
            // swap two bytes
            if data.len() > 1 {
                let i = rng.random_range(0..data.len());
                let j = rng.random_range(0..data.len());
                data.swap(i, j);
            }
        }
    }
    data.truncate(max_len);
}

fn split_lines(data: &[u8]) -> Vec<Vec<u8>> {
    data.split(|&b| b == b'\n').map(|l| l.to_vec()).collect()
}

fn join_lines(lines: &[Vec<u8>]) -> Vec<u8> {
    lines.join(&b'\n')
}

/// Structured mutation of a TOML scenario: values replaced by extremes and other words, keys
/// deleted, duplicated, renamed or unknown, lines moved between tables.
pub fn toml(rng: &mut ChaCha8Rng, data: &mut Vec<u8>, other: &[u8]) {
    let mut lines = split_lines(data);
    if lines.is_empty() {
        lines.push(Vec::new());
    }
    let key_lines: Vec<usize> = (0..lines.len())
        .filter(|&i| {
            let l = &lines[i];
            l.contains(&b'=') && !l.starts_with(b"#")
        })
        .collect();
    let headers: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].starts_with(b"["))
        .collect();
    match rng.random_range(0..9) {
        0..=2 if !key_lines.is_empty() => {
            // new value
            let i = *pick(rng, &key_lines);
            let l = String::from_utf8_lossy(&lines[i]).into_owned();
            let (k, rest) = l.split_once('=').unwrap_or((&l, ""));
            let cur: Option<f64> = rest.split('#').next().and_then(|v| v.trim().parse().ok());
            let v = if cur.is_some() || rng.random_bool(0.7) {
                number(rng, cur)
            } else {
                pick(rng, WORDS).to_string()
            };
            lines[i] = format!("{}= {v}", k).into_bytes();
        }
        3 if !key_lines.is_empty() => {
            let i = *pick(rng, &key_lines);
            lines.remove(i);
        }
        4 if !key_lines.is_empty() => {
            // duplicate a key line (in place or elsewhere)
            let i = *pick(rng, &key_lines);
            let l = lines[i].clone();
            let j = rng.random_range(0..=lines.len());
            lines.insert(j, l);
        }
        5 => {
            // unknown or misspelled key
            let names = [
                "lenght",
                "speed",
                "mass",
                "x",
                "road",
                "seed",
                "class",
                "max_samples",
            ];
            let j = rng.random_range(0..=lines.len());
            let n = *pick(rng, &names);
            let v = number(rng, None);
            lines.insert(j, format!("{n} = {v}").into_bytes());
        }
        6 if !headers.is_empty() => {
            // duplicate or drop a header, or add an unknown table
            let i = *pick(rng, &headers);
            match rng.random_range(0..3) {
                0 => {
                    let h = lines[i].clone();
                    let j = rng.random_range(0..=lines.len());
                    lines.insert(j, h);
                }
                1 => {
                    lines.remove(i);
                }
                _ => {
                    let t = *pick(
                        rng,
                        &["[study]", "[road.x]", "[[road]]", "[run.contact]", "[]"],
                    );
                    lines.insert(i, t.as_bytes().to_vec());
                }
            }
        }
        7 => {
            // take a line from the other entry
            let o = split_lines(other);
            if !o.is_empty() {
                let l = pick(rng, &o).clone();
                let j = rng.random_range(0..=lines.len());
                lines.insert(j, l);
            }
        }
        _ => {
            if lines.len() > 1 {
                let i = rng.random_range(0..lines.len());
                let j = rng.random_range(0..lines.len());
                lines.swap(i, j);
            }
        }
    }
    *data = join_lines(&lines);
}

/// A value-only mutation of a TOML scenario: one `key = value` line gets a new value (an
/// extreme, a neighbour, another word) or, rarely, is deleted. Keeps the file parseable most
/// of the time, so that the stages behind the parser are reached.
pub fn toml_value(rng: &mut ChaCha8Rng, data: &mut Vec<u8>) {
    let mut lines = split_lines(data);
    let key_lines: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].contains(&b'=') && !lines[i].starts_with(b"#"))
        .collect();
    if key_lines.is_empty() {
        return;
    }
    let i = *pick(rng, &key_lines);
    if rng.random_bool(0.1) {
        lines.remove(i);
    } else {
        let l = String::from_utf8_lossy(&lines[i]).into_owned();
        let (k, rest) = l.split_once('=').unwrap_or((&l, ""));
        let cur: Option<f64> = rest.split('#').next().and_then(|v| v.trim().parse().ok());
        let v = match cur {
            Some(_) => number(rng, cur),
            None => pick(rng, WORDS).to_string(),
        };
        lines[i] = format!("{}= {v}", k).into_bytes();
    }
    *data = join_lines(&lines);
}

/// Structured mutation of a CSV table: cells, headers (duplicates, renames), rows (deleted,
/// duplicated, swapped, reversed: time goes backwards or repeats), fields added or dropped.
pub fn csv(rng: &mut ChaCha8Rng, data: &mut Vec<u8>, other: &[u8]) {
    let text = String::from_utf8_lossy(data).into_owned();
    let mut rows: Vec<Vec<String>> = text
        .split('\n')
        .map(|l| l.split(',').map(|c| c.to_string()).collect())
        .collect();
    if rows.is_empty() {
        rows.push(vec![String::new()]);
    }
    let n = rows.len();
    match rng.random_range(0..12) {
        0..=2 => {
            // a cell
            let r = rng.random_range(0..n);
            let row = &mut rows[r];
            if !row.is_empty() {
                let c = rng.random_range(0..row.len());
                let cur = row[c].trim().parse::<f64>().ok();
                row[c] = number(rng, cur);
            }
        }
        3 => {
            // duplicate a header name / column
            let h = &mut rows[0];
            if h.len() > 1 {
                let a = rng.random_range(0..h.len());
                let b = rng.random_range(0..h.len());
                h[b] = h[a].clone();
            }
        }
        4 => {
            // rename a header
            let h = &mut rows[0];
            if !h.is_empty() {
                let c = rng.random_range(0..h.len());
                h[c] = pick(
                    rng,
                    &[
                        "t_s", "q1_m", "x", "", "FSA_N", "location", "t", " t_s ", "T_S",
                    ],
                )
                .to_string();
            }
        }
        5 if n > 2 => {
            // delete rows
            let a = rng.random_range(1..n);
            let b = (a + rng.random_range(1..4)).min(n);
            rows.drain(a..b);
        }
        6 if n > 1 => {
            // duplicate a row
            let r = rng.random_range(1..n);
            let row = rows[r].clone();
            let at = rng.random_range(1..=rows.len());
            rows.insert(at, row);
        }
        7 if n > 2 => {
            // swap two data rows
            let a = rng.random_range(1..n);
            let b = rng.random_range(1..n);
            rows.swap(a, b);
        }
        8 if n > 2 => {
            // reverse the data rows
            rows[1..].reverse();
        }
        9 => {
            // drop or add a field
            let r = rng.random_range(0..n);
            if rng.random_bool(0.5) {
                rows[r].pop();
            } else {
                let v = number(rng, None);
                rows[r].push(v);
            }
        }
        10 => {
            // header only, or header plus one row, or a comment / blank line
            match rng.random_range(0..3) {
                0 => rows.truncate(1),
                1 => rows.truncate(2),
                _ => {
                    let at = rng.random_range(0..=rows.len());
                    let l = pick(rng, &["# comment", "", "\r", "\"a,b\",1"]).to_string();
                    rows.insert(at, vec![l]);
                }
            }
        }
        _ => {
            // a row from the other entry
            let o = String::from_utf8_lossy(other).into_owned();
            let lines: Vec<&str> = o.split('\n').collect();
            if !lines.is_empty() {
                let l = pick(rng, &lines);
                let at = rng.random_range(0..=rows.len());
                rows.insert(at, l.split(',').map(|c| c.to_string()).collect());
            }
        }
    }
    let out: Vec<String> = rows.into_iter().map(|r| r.join(",")).collect();
    *data = out.join("\n").into_bytes();
}

/// Structured mutation of a `.npy` file: header length field, version, dtype, shape
/// (including element counts whose byte size overflows), order, data values and length.
pub fn npy(rng: &mut ChaCha8Rng, data: &mut Vec<u8>) {
    if data.len() < 10 {
        data.extend_from_slice(b"\x93NUMPY\x01\x00\x76\x00");
    }
    match rng.random_range(0..7) {
        0 => {
            // header length field
            let v: u16 = *pick(rng, &[0u16, 1, 9, 0x76, 0x7fff, 0xffff]);
            data[8..10].copy_from_slice(&v.to_le_bytes());
        }
        1 => {
            data[6] = *pick(rng, &[0u8, 1, 2, 3, 4, 255]);
            if data[6] >= 2 && data.len() >= 12 && rng.random_bool(0.5) {
                let v: u32 = *pick(rng, &[0u32, 0x76, 0xffff_ffff, 0x8000_0000]);
                data[8..12].copy_from_slice(&v.to_le_bytes());
            }
        }
        2 | 3 => {
            // replace the shape or the dtype in the header text
            let text = String::from_utf8_lossy(data).into_owned();
            let (from, to) = if rng.random_bool(0.6) {
                let shape = *pick(
                    rng,
                    &[
                        "(2305843009213693952,)",
                        "(18446744073709551615,)",
                        "(-1,)",
                        "()",
                        "(3, 2)",
                        "(0,)",
                        "(1,)",
                        "(99999999999,)",
                        "(abc,)",
                    ],
                );
                match (text.find("'shape': ("), text.find("), }")) {
                    (Some(a), Some(b)) if b > a => (text[a + 10 - 1..b + 1].to_string(), shape),
                    _ => (String::new(), shape),
                }
            } else {
                let d = *pick(
                    rng,
                    &["'<f4'", "'>f8'", "'<i8'", "'|u1'", "'float64'", "'<c16'"],
                );
                ("'<f8'".to_string(), d)
            };
            if !from.is_empty() && text.is_char_boundary(0) {
                let s = String::from_utf8_lossy(data).replacen(&from, to, 1);
                *data = s.into_bytes();
            }
        }
        4 => {
            // a data value
            if data.len() >= 136 {
                let k = (data.len() - 128) / 8;
                if k > 0 {
                    let i = 128 + 8 * rng.random_range(0..k);
                    let v: f64 = *pick(
                        rng,
                        &[
                            f64::NAN,
                            f64::INFINITY,
                            -f64::INFINITY,
                            1e308,
                            -1e308,
                            5e-324,
                            1e300,
                            0.0,
                        ],
                    );
                    data[i..i + 8].copy_from_slice(&v.to_le_bytes());
                }
            }
        }
        5 => {
            // fortran order
            let s = String::from_utf8_lossy(data).replacen("False", "True ", 1);
            *data = s.into_bytes();
        }
        _ => {
            // grow or shrink the data by whole or partial values
            if rng.random_bool(0.5) {
                let n = rng.random_range(1..20);
                data.extend(std::iter::repeat_n(0u8, n));
            } else {
                let n = rng.random_range(0..data.len().min(20) + 1);
                data.truncate(data.len() - n);
            }
        }
    }
}

/// Replace one numeric token of a text (or of the text parts of a binary file) by another
/// number: the token is found around a random byte, so the edit keeps the file's structure
/// (key names, lines, records) and reaches the checks behind the parser. Returns `false` when
/// no numeric token was found near the chosen place.
pub fn number_token(rng: &mut ChaCha8Rng, data: &mut Vec<u8>) -> bool {
    if data.is_empty() {
        return false;
    }
    let is_num = |b: u8| b.is_ascii_digit() || matches!(b, b'.' | b'e' | b'E' | b'+' | b'-');
    // Look forward from a random place for the next digit (at most 4 KiB away).
    let start = rng.random_range(0..data.len());
    let Some(off) = data[start..]
        .iter()
        .take(4096)
        .position(|b| b.is_ascii_digit())
    else {
        return false;
    };
    let mut a = start + off;
    while a > 0 && is_num(data[a - 1]) {
        a -= 1;
    }
    let mut b = start + off;
    while b < data.len() && is_num(data[b]) {
        b += 1;
    }
    let cur = std::str::from_utf8(&data[a..b])
        .ok()
        .and_then(|s| s.parse::<f64>().ok());
    let new = number(rng, cur);
    data.splice(a..b, new.bytes());
    true
}

/// Delete, duplicate or swap whole lines among the first `head` bytes (a text header).
pub fn lines(rng: &mut ChaCha8Rng, data: &mut Vec<u8>, head: usize) {
    let head = head.min(data.len());
    let mut ends: Vec<usize> = data[..head]
        .iter()
        .enumerate()
        .filter(|(_, b)| **b == b'\n')
        .map(|(i, _)| i + 1)
        .collect();
    if ends.len() < 2 {
        return;
    }
    ends.insert(0, 0);
    let k = rng.random_range(0..ends.len() - 1);
    let line = data[ends[k]..ends[k + 1]].to_vec();
    match rng.random_range(0..3) {
        0 => {
            data.drain(ends[k]..ends[k + 1]);
        }
        1 => {
            let at = ends[rng.random_range(0..ends.len())];
            data.splice(at..at, line);
        }
        _ => {
            let j = rng.random_range(0..ends.len() - 1);
            let other = data[ends[j]..ends[j + 1]].to_vec();
            if j != k {
                let (lo, hi) = if j < k { (j, k) } else { (k, j) };
                let (lo_l, hi_l) = if j < k { (other, line) } else { (line, other) };
                // Replace the later span first so the earlier offsets stay valid.
                data.splice(ends[hi]..ends[hi + 1], lo_l);
                data.splice(ends[lo]..ends[lo + 1], hi_l);
            }
        }
    }
}
