//! The page's HTML: as served (an import map onto `/assets/...`), or as one
//! self-contained file (`--html`): the data as JSON in a
//! `<script type="application/json">`, every ES module as text that a small
//! classic script turns into blob URLs and an import map, so the page opens
//! from `file://` with no server and no network.

use std::collections::BTreeMap;

use crate::assets::{self, ASSETS, DESIGN_TEMPLATE, IMPORTS, INDEX_TEMPLATE, RELATIVE_IMPORTS};
use crate::data::Bundle;

const HEAD_MARK: &str = "<!--HOAP:HEAD-->";
const BOOT_MARK: &str = "<!--HOAP:BOOT-->";

/// JSON that is safe inside a `<script>` element: every `<` (which JSON only
/// has inside strings) becomes `\u003c`, so no `</script>` or `<!--` can end it.
pub fn script_json(value: &impl serde::Serialize) -> String {
    serde_json::to_string(value)
        .expect("the viewer's data is serialisable")
        .replace('<', "\\u003c")
}

fn import_map(url_of: impl Fn(&str) -> String) -> String {
    let imports: BTreeMap<&str, String> = IMPORTS.iter().map(|(s, p)| (*s, url_of(p))).collect();
    script_json(&serde_json::json!({ "imports": imports }))
}

/// The page as served by the server.
pub fn served() -> String {
    let head = "<link rel=\"stylesheet\" href=\"assets/style.css\">".to_string();
    let boot = format!(
        "<script type=\"importmap\">{}</script>\n<script type=\"module\">import 'hoap/main.js';</script>",
        import_map(|p| format!("./assets/{p}"))
    );
    INDEX_TEMPLATE
        .replace(HEAD_MARK, &head)
        .replace(BOOT_MARK, &boot)
}

/// The design page as served by the server (`hoap-evo design`).
pub fn design_served() -> String {
    let head = "<link rel=\"stylesheet\" href=\"assets/style.css\">\n<link rel=\"stylesheet\" href=\"assets/design.css\">".to_string();
    let boot = format!(
        "<script type=\"importmap\">{}</script>\n<script type=\"module\">import 'hoap/design.js';</script>",
        import_map(|p| format!("./assets/{p}"))
    );
    DESIGN_TEMPLATE
        .replace(HEAD_MARK, &head)
        .replace(BOOT_MARK, &boot)
}

/// The source of a module as inlined: relative imports rewritten to bare specifiers.
fn inlined_module(path: &str) -> String {
    let text = assets::get(path).map_or("", |a| a.text);
    RELATIVE_IMPORTS
        .iter()
        .filter(|(p, _, _)| *p == path)
        .fold(text.to_string(), |t, (_, from, to)| t.replace(from, to))
}

/// Turns the inlined modules into blob URLs and an import map, then starts the page.
const INLINE_BOOT: &str = r#"<script>
(function () {
  var modules = JSON.parse(document.getElementById('hoap-modules').textContent);
  var urls = {};
  Object.keys(modules.sources).forEach(function (path) {
    urls[path] = URL.createObjectURL(new Blob([modules.sources[path]], { type: 'text/javascript' }));
  });
  var imports = {};
  Object.keys(modules.imports).forEach(function (spec) { imports[spec] = urls[modules.imports[spec]]; });
  var map = document.createElement('script');
  map.type = 'importmap';
  map.textContent = JSON.stringify({ imports: imports });
  document.head.appendChild(map);
  var main = document.createElement('script');
  main.type = 'module';
  main.textContent = "import 'hoap/main.js';";
  document.body.appendChild(main);
})();
</script>"#;

/// One self-contained HTML file of the same view, with `bundle` as its data.
pub fn standalone(bundle: &Bundle) -> String {
    let css = assets::get("style.css").map_or("", |a| a.text);
    let head = format!("<style>\n{css}\n</style>");
    let sources: BTreeMap<&str, String> = ASSETS
        .iter()
        .filter(|a| a.mime.starts_with("text/javascript"))
        .map(|a| (a.path, inlined_module(a.path)))
        .collect();
    let imports: BTreeMap<&str, &str> = IMPORTS.iter().copied().collect();
    let modules = serde_json::json!({ "sources": sources, "imports": imports });
    let boot = format!(
        "<script type=\"application/json\" id=\"hoap-data\">{}</script>\n\
         <script type=\"application/json\" id=\"hoap-modules\">{}</script>\n{INLINE_BOOT}",
        script_json(bundle),
        script_json(&modules)
    );
    INDEX_TEMPLATE
        .replace(HEAD_MARK, &head)
        .replace(BOOT_MARK, &boot)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn script_json_cannot_close_its_script_element() {
        let s = script_json(&serde_json::json!({"a": "</script><!-- x"}));
        assert!(!s.contains('<'), "{s}");
        let back: serde_json::Value = serde_json::from_str(&s).unwrap();
        assert_eq!(back["a"], "</script><!-- x");
    }

    #[test]
    fn inlined_modules_have_no_relative_imports() {
        for a in ASSETS
            .iter()
            .filter(|a| a.mime.starts_with("text/javascript"))
        {
            let t = inlined_module(a.path);
            for bad in ["from './", "from \"./", "from '../", "from \"../"] {
                assert!(
                    !t.contains(bad),
                    "{} still imports relatively ({bad})",
                    a.path
                );
            }
        }
    }

    #[test]
    fn served_page_has_the_import_map_and_no_placeholders() {
        let html = served();
        assert!(html.contains("\"three\":\"./assets/vendor/three/three.module.js\""));
        assert!(!html.contains("HOAP:"));
        let html = design_served();
        assert!(html.contains("import 'hoap/design.js'"));
        assert!(!html.contains("HOAP:"));
    }
}
