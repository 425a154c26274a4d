//! The crate graph is the one `docs/architecture.md` §1 documents: the co-simulation loop sits
//! above body and flow, the body knows no flow solver, the flow knows neither the body's model
//! nor the controller, and the controller depends on nothing.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use std::collections::BTreeSet;
use std::path::Path;

/// The workspace crates a member's `[dependencies]` name (dev-dependencies excluded).
fn workspace_dependencies(manifest: &Path) -> BTreeSet<String> {
    let text = std::fs::read_to_string(manifest).unwrap();
    let doc: toml::Table = toml::from_str(&text).unwrap();
    doc.get("dependencies")
        .and_then(|d| d.as_table())
        .map(|d| {
            d.keys()
                .filter(|k| k.starts_with("flowtank-"))
                .cloned()
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn the_crate_graph_is_the_documented_one() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let expected: [(&str, &[&str]); 7] = [
        ("controller", &[]),
        ("seam", &[]),
        ("sim", &["flowtank-controller", "flowtank-seam"]),
        ("fsi", &["flowtank-seam"]),
        (
            "cosim",
            &[
                "flowtank-controller",
                "flowtank-fsi",
                "flowtank-seam",
                "flowtank-sim",
            ],
        ),
        (
            "validation",
            &["flowtank-controller", "flowtank-fsi", "flowtank-sim"],
        ),
        (
            ".",
            &[
                "flowtank-controller",
                "flowtank-cosim",
                "flowtank-fsi",
                "flowtank-seam",
                "flowtank-sim",
                "flowtank-validation",
            ],
        ),
    ];
    for (folder, deps) in expected {
        let got = workspace_dependencies(&root.join(folder).join("Cargo.toml"));
        let want: BTreeSet<String> = deps.iter().map(|d| (*d).to_owned()).collect();
        assert_eq!(got, want, "{folder}/Cargo.toml");
    }
}
