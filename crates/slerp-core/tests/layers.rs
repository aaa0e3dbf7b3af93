//! The strata of `src/` as a rule: each folder is a layer and may use only the layers below
//! it (and itself):
//!
//! `base` < `codec` < `simd` < `kernels` < `curves` < `anim` < `reduce`
//!
//! Every `crate::name` a file names (outside comments) is mapped to the folder that holds
//! `name` (a module file or folder there, or one of the crate root's re-exported items); a
//! name no folder holds fails, so a new module must be put in a layer. `src/` holds `lib.rs`
//! and the layer folders only.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

const LAYERS: [&str; 7] = [
    "base", "codec", "simd", "kernels", "curves", "anim", "reduce",
];

/// Items of the crate root that are not modules: where each comes from.
const ROOT_ITEMS: [(&str, &str); 6] = [
    ("CoreError", "base"),
    ("Result", "base"),
    ("Quat", "base"),
    ("Real", "base"),
    ("Path", "kernels"),
    ("dispatch", "simd"), // `crate::dispatch!`, the macro of simd/par.rs
];

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// name → layer index, for the modules of each layer folder and the root's items.
fn owners(src: &Path) -> BTreeMap<String, usize> {
    let mut m = BTreeMap::new();
    for (rank, layer) in LAYERS.iter().enumerate() {
        m.insert(layer.to_string(), rank);
        for e in fs::read_dir(src.join(layer)).unwrap() {
            let p = e.unwrap().path();
            let stem = p.file_stem().unwrap().to_str().unwrap().to_string();
            if stem != "mod" {
                let was = m.insert(stem.clone(), rank);
                assert!(was.is_none_or(|r| r == rank), "{stem} is in two layers");
            }
        }
    }
    for (name, layer) in ROOT_ITEMS {
        m.insert(
            name.into(),
            LAYERS.iter().position(|l| *l == layer).unwrap(),
        );
    }
    m
}

/// The names `n` of every `crate::n` (and `crate::{n, ...}`) in `text`, comments left out.
fn crate_names(text: &str) -> Vec<String> {
    let mut names = Vec::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap();
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            let before = rest[..at].chars().next_back();
            rest = &rest[at + "crate::".len()..];
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$') {
                continue; // `$crate::` (a macro's own path) or a longer identifier
            }
            if let Some(group) = rest.strip_prefix('{') {
                let inner = &group[..group.find('}').unwrap_or(group.len())];
                names.extend(inner.split(',').map(|s| ident(s.trim())));
            } else {
                names.push(ident(rest));
            }
        }
    }
    names.retain(|n| !n.is_empty());
    names
}

fn ident(s: &str) -> String {
    s.chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

/// `(file, name, name's layer)` for each name a file of layer `rank` may not use, and the
/// names no layer holds (layer `None`).
fn violations(
    owners: &BTreeMap<String, usize>,
    rank: usize,
    file: &str,
    text: &str,
) -> Vec<(String, String, Option<&'static str>)> {
    crate_names(text)
        .into_iter()
        .filter_map(|n| match owners.get(&n) {
            Some(&r) if r <= rank => None,
            Some(&r) => Some((file.to_string(), n, Some(LAYERS[r]))),
            None => Some((file.to_string(), n, None)),
        })
        .collect()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn each_layer_uses_only_the_layers_below() {
    let src = src();
    let owners = owners(&src);
    let mut bad = Vec::new();
    let mut checked = 0;
    for (rank, layer) in LAYERS.iter().enumerate() {
        let mut files = Vec::new();
        rust_files(&src.join(layer), &mut files);
        for f in files {
            let text = fs::read_to_string(&f).unwrap();
            let rel = f.strip_prefix(&src).unwrap().display().to_string();
            bad.extend(violations(&owners, rank, &rel, &text));
            checked += 1;
        }
    }
    assert!(
        checked > 40,
        "only {checked} files found under {}",
        src.display()
    );
    assert!(
        bad.is_empty(),
        "uses across the layers ({}): {bad:#?}",
        LAYERS.join(" < ")
    );
}

#[test]
fn src_holds_lib_rs_and_the_layer_folders_only() {
    let mut found: Vec<String> = fs::read_dir(src())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_str().unwrap().to_string())
        .collect();
    found.sort();
    let mut expected: Vec<String> = LAYERS.iter().map(|s| s.to_string()).collect();
    expected.push("lib.rs".into());
    expected.sort();
    assert_eq!(found, expected);
}

#[test]
fn the_rule_sees_a_use_from_above_and_an_unknown_name() {
    let owners = owners(&src());
    let kernels = LAYERS.iter().position(|l| *l == "kernels").unwrap();
    let text = "use crate::quat::{self, Quat};\n\
                use crate::{batch, track::Track}; // a curve, from a kernel\n\
                // crate::fk in a comment is not a use\n\
                let x = $crate::real::Real::to_f64(y);\n\
                fn f() -> crate::Result<()> { crate::nowhere::g() }\n";
    assert_eq!(
        crate_names(text),
        ["quat", "batch", "track", "Result", "nowhere"]
    );
    assert_eq!(
        violations(&owners, kernels, "kernels/x.rs", text),
        [
            (
                "kernels/x.rs".to_string(),
                "track".to_string(),
                Some("curves")
            ),
            ("kernels/x.rs".to_string(), "nowhere".to_string(), None),
        ]
    );
    let curves = kernels + 1;
    assert_eq!(
        violations(&owners, curves, "curves/x.rs", text),
        [("curves/x.rs".to_string(), "nowhere".to_string(), None)]
    );
}
