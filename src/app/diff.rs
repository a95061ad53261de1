//! What changed between the command files already in a folder and the ones
//! a re-plan makes: a diff per value (`$D_TGT,950` to `$D_TGT,900`; a
//! target's `radius=`; a Slocum `b_arg:`), comment lines left out.

use std::collections::BTreeMap;

/// One file's changed values, as lines a pilot reads.
pub fn value_diff(file: &str, old: Option<&str>, new: &str) -> Vec<String> {
    let Some(old) = old else {
        return vec![format!("{file}: new file")];
    };
    let (a, b) = (values(old), values(new));
    let mut out = Vec::new();
    for (k, v) in &b {
        match a.get(k) {
            Some(w) if w == v => {}
            Some(w) => out.push(format!("{file}: {k}: {w} -> {v}")),
            None => out.push(format!("{file}: {k}: added {v}")),
        }
    }
    for (k, w) in &a {
        if !b.contains_key(k) {
            out.push(format!("{file}: {k}: removed (was {w})"));
        }
    }
    out
}

/// The values of a command file by key: `$NAME,value` lines, `NAME k=v`
/// target lines (key `NAME k`), `b_arg: name(unit) value` lines (key
/// `name(unit)`, numbered when repeated), other lines by their number.
/// Comments (`/`, `#` lines, and `#` after a value) are no values.
fn values(text: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let mut put = |k: String, v: String| {
        let mut key = k.clone();
        let mut i = 1;
        while out.contains_key(&key) {
            i += 1;
            key = format!("{k} #{i}");
        }
        out.insert(key, v);
    };
    for (i, line) in text.lines().enumerate() {
        let l = line.split('#').next().unwrap_or("").trim();
        if l.is_empty() || l.starts_with('/') {
            continue;
        }
        if let Some(rest) = l.strip_prefix('$') {
            let (k, v) = rest.split_once(',').unwrap_or((rest, ""));
            put(format!("${k}"), v.trim().to_string());
        } else if let Some(rest) = l.strip_prefix("b_arg:") {
            let mut t = rest.split_whitespace();
            let k = t.next().unwrap_or("").to_string();
            put(k, t.collect::<Vec<_>>().join(" "));
        } else if l.contains('=') && !l.starts_with('<') {
            let mut t = l.split_whitespace();
            let name = t.next().unwrap_or("").to_string();
            let mut plain = true;
            for kv in t {
                if let Some((k, v)) = kv.split_once('=') {
                    put(format!("{name} {k}"), v.to_string());
                    plain = false;
                }
            }
            if plain {
                let (k, v) = name.split_once('=').unwrap_or((&name, ""));
                put(k.to_string(), v.to_string());
            }
        } else {
            put(format!("line {}", i + 1), l.to_string());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_value() {
        let old =
            "/ header\n$D_TGT,950\n$T_DIVE,632\n$GO\nM1 lat=7006.3 lon=838.4 radius=1500 goto=M2\n";
        let new = "/ other header\n$D_TGT,900\n$T_DIVE,632\n$GO\nM1 lat=7006.3 lon=838.4 radius=1000 goto=M2\n$HEADING,-1\n";
        let d = value_diff("cmdfile", Some(old), new);
        assert_eq!(
            d,
            [
                "cmdfile: $D_TGT: 950 -> 900",
                "cmdfile: $HEADING: added -1",
                "cmdfile: M1 radius: 1500 -> 1000"
            ]
        );
        let s = value_diff(
            "yo01.ma",
            Some("b_arg: d_target_depth(m) 950 # x\nb_arg: c_target_depth(m) 3\n"),
            "b_arg: d_target_depth(m) 900 # y\n",
        );
        assert_eq!(
            s,
            [
                "yo01.ma: d_target_depth(m): 950 -> 900",
                "yo01.ma: c_target_depth(m): removed (was 3)"
            ]
        );
        assert_eq!(value_diff("t", None, "x"), ["t: new file"]);
        assert!(value_diff("t", Some(new), new).is_empty());
    }
}
