//! The layering, as a test: every `crate::` and `super::` path in `src/` and in the
//! simulator's crate (`simulator/src/`, which cannot import this crate at all) is an edge
//! between the top-level modules, and none may point up a layer, across the siblings of the
//! gates, fitters and campaigns, or round a cycle; inside a folder, no two files may import
//! each other round a cycle either (a file may use its folder's `mod.rs`).
//!
//! The layers, low to high (a module may import its own layer's lower neighbours only where
//! listed, and any lower layer):
//! 0. the analytic model (re-exported from `testbed-model`) and the utilities: `names`,
//!    `output`, `plot`;
//! 1. `sim`, the simulator;
//! 2. `readings`, what a run's sensors said;
//! 3. `validation`, `identify`, `campaign` (siblings: none imports another) and `viewer`;
//! 4. `cli`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Each top-level module's layer.
const LAYERS: &[(&str, u32)] = &[
    ("terramech", 0),
    ("data", 0),
    ("analysis", 0),
    ("query", 0),
    ("report", 0),
    ("rng", 0),
    ("names", 0),
    ("output", 0),
    ("plot", 0),
    ("sim", 1),
    ("readings", 2),
    ("validation", 3),
    ("identify", 3),
    ("campaign", 3),
    ("viewer", 3),
    ("cli", 4),
];

/// Modules of one layer that may not import each other.
const SIBLINGS: &[&str] = &["validation", "identify", "campaign", "viewer"];

/// `text` without its comments and the contents of its string and character literals (a
/// path in a message or a doc is not an import).
fn code_only(text: &str) -> String {
    let b = text.as_bytes();
    let (mut out, mut i) = (String::with_capacity(text.len()), 0);
    while i < b.len() {
        match b[i] {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                let end = text[i + 2..].find("*/").map_or(b.len(), |k| i + 2 + k + 2);
                i = end;
            }
            b'r' if (b.get(i + 1) == Some(&b'"') || b.get(i + 1) == Some(&b'#'))
                && (i == 0
                    || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_')
                    || (b[i - 1] == b'b' && (i == 1 || !b[i - 2].is_ascii_alphanumeric()))) =>
            {
                let hashes = b[i + 1..].iter().take_while(|&&c| c == b'#').count();
                if b.get(i + 1 + hashes) != Some(&b'"') {
                    out.push('r');
                    i += 1;
                    continue;
                }
                let close = format!("\"{}", "#".repeat(hashes));
                let from = i + 2 + hashes;
                i = text[from..]
                    .find(&close)
                    .map_or(b.len(), |k| from + k + close.len());
                out.push_str("\"\"");
            }
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
                i += 1;
                out.push_str("\"\"");
            }
            // A character literal ('x', '\n', '"'), not a lifetime ('a).
            b'\'' if b.get(i + 2) == Some(&b'\'') || b.get(i + 1) == Some(&b'\\') => {
                i += 1;
                while i < b.len() && b[i] != b'\'' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
                i += 1;
                out.push_str("' '");
            }
            _ => {
                let c = text[i..].chars().next().unwrap();
                out.push(c);
                i += c.len_utf8();
            }
        }
    }
    out
}

/// The module path of a file under `src/` (`src/sim/run.rs` → [sim, run]; `mod.rs` is its
/// folder).
fn module_of(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    let last = parts.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if stem != "mod" && stem != "lib" && stem != "main" {
        parts.push(stem.to_string());
    }
    parts
}

fn ident_at(code: &str, at: usize) -> Option<&str> {
    let rest = &code[at..];
    let n = rest
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(rest.len());
    (n > 0).then(|| &rest[..n])
}

/// Every module path a file's code names: `crate::a::b`, `super::a` (resolved against the
/// file's module), each path of a `crate::{a, b::{c, d as e}, *}` tree. Paths are resolved
/// against the file's module, not an inline `mod m { … }` inside it (a `super::` there is read
/// one level too high: within the same top-level module for the files of this project).
fn targets(module: &[String], code: &str) -> Vec<Vec<String>> {
    let mut found = Vec::new();
    let bytes = code.as_bytes();
    for (at, _) in code.match_indices("crate::").chain(code.match_indices("super::")) {
        if at > 0 && (bytes[at - 1].is_ascii_alphanumeric() || bytes[at - 1] == b'_' || bytes[at - 1] == b':')
        {
            continue;
        }
        let mut base: Vec<String> = if code[at..].starts_with("crate::") {
            Vec::new()
        } else {
            module.to_vec()
        };
        let mut i = at;
        loop {
            if code[i..].starts_with("crate::") {
                i += 7;
            } else if code[i..].starts_with("super::") {
                base.pop();
                i += 7;
            } else {
                break;
            }
        }
        tree(code, i, base, &mut found);
    }
    found
}

fn skip_space(code: &str, i: usize) -> usize {
    i + code[i..].len() - code[i..].trim_start().len()
}

/// The paths of the use tree at `code[i..]` under `base`, into `out`; returns where it ends.
fn tree(code: &str, i: usize, base: Vec<String>, out: &mut Vec<Vec<String>>) -> usize {
    let mut i = skip_space(code, i);
    if code[i..].starts_with('{') {
        i += 1;
        loop {
            i = skip_space(code, i);
            if i >= code.len() || code[i..].starts_with('}') {
                return i + 1;
            }
            let end = tree(code, i, base.clone(), out);
            i = skip_space(code, end.max(i + 1));
            if code[i..].starts_with(',') {
                i += 1;
            }
        }
    }
    match ident_at(code, i) {
        Some("self") | None => {
            out.push(base);
            i
        }
        Some(name) => {
            let mut t = base;
            t.push(name.to_string());
            let j = i + name.len();
            if code[j..].starts_with("::") {
                return tree(code, j + 2, t, out);
            }
            out.push(t);
            // `a as b` names a; the b is no path.
            let k = skip_space(code, j);
            match code[k..].strip_prefix("as") {
                Some(rest) if rest.starts_with(char::is_whitespace) => {
                    let r = skip_space(code, k + 2);
                    r + ident_at(code, r).map_or(0, str::len)
                }
                _ => j,
            }
        }
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// (importing module path, imported module path) for every path in `src/`.
fn edges(src: &Path) -> Vec<(Vec<String>, Vec<String>)> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    files.sort();
    let mut all = Vec::new();
    for f in files {
        let rel = f.strip_prefix(src).unwrap();
        let module = module_of(rel);
        let code = code_only(&std::fs::read_to_string(&f).unwrap());
        for t in targets(&module, &code) {
            all.push((module.clone(), t));
        }
    }
    all
}

/// The top-level edges a → b (a ≠ b) with a file that makes each.
fn top_edges(edges: &[(Vec<String>, Vec<String>)]) -> BTreeMap<(String, String), String> {
    let mut out = BTreeMap::new();
    for (from, to) in edges {
        let (Some(a), Some(b)) = (from.first(), to.first()) else {
            continue;
        };
        if a != b {
            out.entry((a.clone(), b.clone()))
                .or_insert_with(|| from.join("::"));
        }
    }
    out
}

/// The strongly connected components of more than one node.
fn cycles(nodes: &BTreeSet<String>, edges: &BTreeSet<(String, String)>) -> Vec<Vec<String>> {
    // Reachability by repeated squaring is plenty for a few dozen nodes.
    let reach = |a: &String| -> BTreeSet<String> {
        let mut seen = BTreeSet::new();
        let mut stack = vec![a.clone()];
        while let Some(x) = stack.pop() {
            for (p, q) in edges {
                if *p == x && seen.insert(q.clone()) {
                    stack.push(q.clone());
                }
            }
        }
        seen
    };
    let reaches: BTreeMap<&String, BTreeSet<String>> = nodes.iter().map(|n| (n, reach(n))).collect();
    let mut done = BTreeSet::new();
    let mut out = Vec::new();
    for n in nodes {
        if done.contains(n) {
            continue;
        }
        let comp: Vec<String> = nodes
            .iter()
            .filter(|m| *m == n || (reaches[n].contains(*m) && reaches[*m].contains(n)))
            .cloned()
            .collect();
        done.extend(comp.iter().cloned());
        if comp.len() > 1 {
            out.push(comp);
        }
    }
    out
}

/// What is wrong with the top-level graph: upward edges, sibling edges, cycles.
fn top_level_faults(edges: &[(Vec<String>, Vec<String>)]) -> Vec<String> {
    let layer: BTreeMap<&str, u32> = LAYERS.iter().copied().collect();
    let mut faults = Vec::new();
    let top = top_edges(edges);
    for ((a, b), file) in &top {
        match (layer.get(a.as_str()), layer.get(b.as_str())) {
            (Some(la), Some(lb)) if lb > la => faults.push(format!("{file} imports {b}, a higher layer")),
            (Some(_), Some(_)) if SIBLINGS.contains(&a.as_str()) && SIBLINGS.contains(&b.as_str()) => {
                faults.push(format!("{file} imports its sibling {b}"))
            }
            (None, _) => faults.push(format!(
                "the top-level module {a} has no layer in tests/layers.rs"
            )),
            (Some(_), None) => faults.push(format!(
                "{file} imports {b}, which is no top-level module with a layer in tests/layers.rs"
            )),
            _ => {}
        }
    }
    let nodes: BTreeSet<String> = top.keys().flat_map(|(a, b)| [a.clone(), b.clone()]).collect();
    let set: BTreeSet<(String, String)> = top.into_keys().collect();
    for c in cycles(&nodes, &set) {
        faults.push(format!("a cycle among the top-level modules: {}", c.join(" ↔ ")));
    }
    faults
}

/// Cycles among the files and subfolders of one folder: an import from `a/x/y.rs` of `a/z`
/// is the edge x → z in `a/`. Only modules (`modules`: files and folders) are nodes, so an item
/// of the folder's `mod.rs` is none, and edges from and to the folder's own `mod.rs` (which
/// declares the others) are left out.
fn folder_cycles(edges: &[(Vec<String>, Vec<String>)], modules: &BTreeSet<Vec<String>>) -> Vec<String> {
    let mut by_folder: BTreeMap<Vec<String>, BTreeSet<(String, String)>> = BTreeMap::new();
    for (from, to) in edges {
        let c = from.iter().zip(to).take_while(|(a, b)| a == b).count();
        if c >= from.len() || c >= to.len() || !modules.contains(&to[..=c].to_vec()) {
            continue;
        }
        let e = (from[c].clone(), to[c].clone());
        by_folder.entry(from[..c].to_vec()).or_default().insert(e);
    }
    let mut faults = Vec::new();
    for (folder, es) in by_folder {
        let nodes: BTreeSet<String> = es.iter().flat_map(|(a, b)| [a.clone(), b.clone()]).collect();
        for c in cycles(&nodes, &es) {
            faults.push(format!("a cycle in {}/: {}", folder.join("/"), c.join(" ↔ ")));
        }
    }
    faults
}

#[test]
fn no_import_runs_up_a_layer_across_siblings_or_round_a_cycle() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut e = edges(&root.join("src"));
    e.extend(edges(&root.join("simulator/src")));
    assert!(
        e.len() > 100,
        "only {} paths found: the parser is broken",
        e.len()
    );
    let mut faults = top_level_faults(&e);
    faults.extend(folder_cycles(&e, &modules(&e)));
    assert!(faults.is_empty(), "{}", faults.join("\n"));
}

/// The modules that import something: every file of the tree, as module paths, and the
/// folders above them.
fn modules(edges: &[(Vec<String>, Vec<String>)]) -> BTreeSet<Vec<String>> {
    let mut out = BTreeSet::new();
    for (from, _) in edges {
        for k in 1..=from.len() {
            out.insert(from[..k].to_vec());
        }
    }
    out
}

/// The edges of a made-up tree of (file, text) pairs.
fn edges_of(files: &[(&str, &str)]) -> Vec<(Vec<String>, Vec<String>)> {
    let mut all = Vec::new();
    for (f, text) in files {
        let module = module_of(Path::new(f));
        for t in targets(&module, &code_only(text)) {
            all.push((module.clone(), t));
        }
    }
    all
}

// The check can fail for each reason it names: an upward import (sim using validation, as
// the estimator did), a sibling import (campaign reaching into validation), a cycle through
// the command line (validation calling cli), and two files of a folder importing each other
// (rig.rs and record.rs); and it is not fooled by a path in a comment, a string or a doc.
#[test]
fn the_check_fails_on_each_fault_it_names() {
    let up = edges_of(&[("sim/estimator.rs", "use crate::validation::STROKE_WINDOW_DEG;")]);
    assert!(
        top_level_faults(&up)[0].contains("a higher layer"),
        "{:?}",
        top_level_faults(&up)
    );
    let sibling = edges_of(&[("campaign/exec.rs", "let s = crate::validation::leg_state(w);")]);
    assert!(top_level_faults(&sibling)[0].contains("sibling"));
    let cycle = edges_of(&[
        ("validation/mod.rs", "crate::cli::count(n)"),
        ("cli/validate.rs", "use crate::validation::run_suite;"),
    ]);
    let f = top_level_faults(&cycle);
    assert!(
        f.iter()
            .any(|m| m.contains("a cycle among the top-level modules: cli ↔ validation")),
        "{f:?}"
    );
    let folder = edges_of(&[
        ("identify/rig.rs", "use super::record::{Identified, RecordMeta};"),
        ("identify/record.rs", "pub rig: Option<super::rig::RigReport>,"),
    ]);
    assert_eq!(
        folder_cycles(&folder, &modules(&folder)),
        ["a cycle in identify/: record ↔ rig"]
    );
    // A cycle through a subfolder's file (rig/strokes.rs and record.rs), and none from an
    // item of a folder's mod.rs that a file shares its name with.
    let deeper = edges_of(&[
        (
            "identify/rig/strokes.rs",
            "use crate::identify::record::RecordMeta;",
        ),
        ("identify/record.rs", "use super::rig::RigReport;"),
    ]);
    assert_eq!(
        folder_cycles(&deeper, &modules(&deeper)),
        ["a cycle in identify/: record ↔ rig"]
    );
    let item = edges_of(&[
        ("identify/plate.rs", "super::stderr(v)"),
        ("identify/stderr_user.rs", "use super::plate::x;"),
    ]);
    assert!(folder_cycles(&item, &modules(&item)).is_empty());
    // Groups, nested and renamed, and globs.
    let grouped = edges_of(&[(
        "sim/run.rs",
        "use crate::{sim::{math::{DVec3, DQuat}, msgs}, readings as r, names::*};",
    )]);
    let f = top_level_faults(&grouped);
    assert!(
        f.len() == 1 && f[0].contains("imports readings, a higher layer"),
        "{f:?}"
    );
    let nested = edges_of(&[("sim/run.rs", "use crate::{sim::{a, b}, validation::X};")]);
    assert!(top_level_faults(&nested)[0].contains("imports validation"));
    let quiet = edges_of(&[(
        "sim/run.rs",
        "// crate::cli::x\n/// [`x`](crate::validation::y)\nlet s = \"crate::cli::z\"; let r = r#\"crate::cli\"#; let b = br\"crate::cli\";",
    )]);
    assert!(quiet.is_empty(), "{quiet:?}");
    let unknown = edges_of(&[("newmod/a.rs", "use crate::sim::run;")]);
    assert!(top_level_faults(&unknown)[0].contains("has no layer"));
    let nowhere = edges_of(&[("sim/a.rs", "use crate::simulation::run;")]);
    assert!(top_level_faults(&nowhere)[0].contains("no top-level module"));
}
