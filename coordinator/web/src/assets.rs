//! The page's files, embedded in the binary: looked up by exact name in a
//! fixed table, never on the filesystem (so no request can reach a file
//! outside it).

/// One embedded file.
#[derive(Clone, Copy, Debug)]
pub struct Asset {
    /// Path under `/assets/`.
    pub path: &'static str,
    pub mime: &'static str,
    pub text: &'static str,
}

macro_rules! asset {
    ($path:literal, $mime:expr) => {
        Asset {
            path: $path,
            mime: $mime,
            text: include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/", $path)),
        }
    };
}

const JS: &str = "text/javascript; charset=utf-8";

/// Every file the page may load.
pub const ASSETS: &[Asset] = &[
    asset!("style.css", "text/css; charset=utf-8"),
    asset!("js/main.js", JS),
    asset!("js/api.js", JS),
    asset!("js/scene.js", JS),
    asset!("js/player.js", JS),
    asset!("js/plots.js", JS),
    asset!("js/no-mesh-loader.js", JS),
    asset!("design.css", "text/css; charset=utf-8"),
    asset!("js/design.js", JS),
    asset!("js/grid.js", JS),
    asset!("js/footstep.js", JS),
    asset!("vendor/three/three.module.js", JS),
    asset!("vendor/three/three.core.js", JS),
    asset!("vendor/three/OrbitControls.js", JS),
    asset!("vendor/urdf-loader/URDFLoader.js", JS),
    asset!("vendor/urdf-loader/URDFClasses.js", JS),
    asset!("vendor/three/LICENSE", "text/plain; charset=utf-8"),
    asset!("vendor/urdf-loader/LICENSE", "text/plain; charset=utf-8"),
];

/// The HTML template of the page (see `page`).
pub const INDEX_TEMPLATE: &str =
    include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/index.html"));

/// The HTML template of the design page (see `page`).
pub const DESIGN_TEMPLATE: &str =
    include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/design.html"));

/// The import map: bare specifier -> asset path. The page's own modules and
/// urdf-loader import only these; urdf-loader's mesh loaders (STL, Collada)
/// map to a stub, as the HOAP-1 URDF has boxes only.
pub const IMPORTS: &[(&str, &str)] = &[
    ("three", "vendor/three/three.module.js"),
    ("three/core", "vendor/three/three.core.js"),
    (
        "three/addons/OrbitControls.js",
        "vendor/three/OrbitControls.js",
    ),
    ("urdf-loader", "vendor/urdf-loader/URDFLoader.js"),
    ("urdf-loader/classes", "vendor/urdf-loader/URDFClasses.js"),
    (
        "three/examples/jsm/loaders/STLLoader.js",
        "js/no-mesh-loader.js",
    ),
    (
        "three/examples/jsm/loaders/ColladaLoader.js",
        "js/no-mesh-loader.js",
    ),
    ("hoap/main.js", "js/main.js"),
    ("hoap/api.js", "js/api.js"),
    ("hoap/scene.js", "js/scene.js"),
    ("hoap/player.js", "js/player.js"),
    ("hoap/plots.js", "js/plots.js"),
    ("hoap/design.js", "js/design.js"),
    ("hoap/grid.js", "js/grid.js"),
    ("hoap/footstep.js", "js/footstep.js"),
];

/// Relative imports of the vendored modules, rewritten to bare specifiers
/// when the modules are inlined as blob URLs (which cannot resolve relative
/// URLs): (file, import as written, replacement).
pub const RELATIVE_IMPORTS: &[(&str, &str, &str)] = &[
    (
        "vendor/three/three.module.js",
        "from './three.core.js'",
        "from 'three/core'",
    ),
    (
        "vendor/urdf-loader/URDFLoader.js",
        "from './URDFClasses.js'",
        "from 'urdf-loader/classes'",
    ),
];

/// The embedded file at `path` (exact match), if any.
pub fn get(path: &str) -> Option<&'static Asset> {
    ASSETS.iter().find(|a| a.path == path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_import_names_an_embedded_module() {
        for (spec, path) in IMPORTS {
            let a = get(path).unwrap_or_else(|| panic!("{spec} -> {path} is not embedded"));
            assert!(a.mime.starts_with("text/javascript"), "{path}");
        }
    }

    #[test]
    fn the_rewritten_relative_imports_are_in_the_vendored_files() {
        // A refresh of the vendored files that changes these imports must
        // update RELATIVE_IMPORTS, or the self-contained page breaks.
        for (path, from, _) in RELATIVE_IMPORTS {
            let text = get(path).expect("embedded").text;
            assert!(text.contains(from), "{path} no longer has `{from}`");
        }
    }
}
