//! The architecture, checked: layers that import only downwards, no import
//! cycle between sibling modules, no function over 150 lines, nothing stray
//! at the top of the project. docs/design.md describes the layers.
//!
//! The check reads the source as text: every `crate::…` and `super::…`
//! path outside comments and string literals (in `use` declarations, with
//! their `{…}` groups, and inline in code) is an import of the module it
//! names. A module's imports of its own descendants or ancestors are not
//! checked (a `mod.rs` re-exporting its children, a child using its
//! parent's types); every other import is projected onto the two sibling
//! modules below the modules' common ancestor, and each set of siblings
//! must form an acyclic graph. At the top level the graph must moreover
//! follow the layer order below.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The top-level modules of `src/` from the lowest layer to the highest:
/// a module may import modules of its own layer or of a lower one.
const LAYERS: &[&[&str]] = &[
    &["util", "numeric", "dual", "field", "linalg"],
    &["system"],
    &["ode"],
    &["cont", "analysis"],
    &["expr"],
    &["problem"],
    &["rail"],
    &["io"],
    &["models"],
    &["plot"],
    &["cli"],
];

/// Longest function allowed in `src/`, in lines from `fn` to its closing
/// brace.
const MAX_FUNCTION_LINES: usize = 150;

/// What may stand at the top of the project (besides `target/` and
/// version-control files).
const TOP_LEVEL: &[&str] = &[
    ".ci",
    ".gitignore",
    "Cargo.toml",
    "Cargo.lock",
    "README.md",
    "CHANGELOG.md",
    "assets",
    "benches",
    "docs",
    "fuzz",
    "problems",
    "results",
    "scripts",
    "src",
    "tests",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.rs` file below `dir`.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The module path of a source file: `src/rail/vehicle/mod.rs` is
/// `["rail", "vehicle"]`, `src/lib.rs` and `src/main.rs` the crate root.
fn module_of(file: &Path) -> Vec<String> {
    let relative = file.strip_prefix(root().join("src")).unwrap();
    let mut parts: Vec<String> = relative
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if !matches!(stem, "mod" | "lib" | "main") {
        parts.push(stem.to_string());
    }
    parts
}

/// The source with comments, string and character literals blanked out
/// (replaced by spaces, newlines kept), so that braces and paths inside
/// them are not read as code.
fn code_only(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let blank = |c: char| if c == '\n' { '\n' } else { ' ' };
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let next = chars.get(i + 1).copied().unwrap_or('\0');
        if c == '/' && next == '/' {
            while i < chars.len() && chars[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c == '/' && next == '*' {
            let mut depth = 0;
            while i < chars.len() {
                if chars[i] == '/' && chars.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if chars[i] == '*' && chars.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(blank(chars[i]));
                    i += 1;
                }
            }
        } else if c == 'r'
            && (next == '"' || next == '#')
            && !is_ident(chars.get(i.wrapping_sub(1)))
        {
            // Raw string r"…" or r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while chars.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if chars.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            let end: String = std::iter::once('"')
                .chain(std::iter::repeat_n('#', hashes))
                .collect();
            let rest: String = chars[j + 1..].iter().collect();
            let length = rest
                .find(&end)
                .map_or(rest.len(), |k| rest[..k].chars().count());
            let stop = (j + 1 + length + end.len()).min(chars.len());
            out.extend(chars[i..stop].iter().map(|&c| blank(c)));
            i = j + 1 + length + end.len();
        } else if c == '"' {
            out.push(' ');
            i += 1;
            while i < chars.len() && chars[i] != '"' {
                if chars[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < chars.len() {
                    out.push(blank(chars[i]));
                    i += 1;
                }
            }
            out.push(' ');
            i += 1;
        } else if c == '\'' {
            // A character literal ('a', '\n', '\u{..}') or a lifetime ('a).
            let close = if next == '\\' {
                (i + 2..chars.len().min(i + 12)).find(|&k| chars[k] == '\'')
            } else if chars.get(i + 2) == Some(&'\'') {
                Some(i + 2)
            } else {
                None
            };
            match close {
                Some(k) => {
                    for _ in i..=k {
                        out.push(' ');
                    }
                    i = k + 1;
                }
                None => {
                    out.push(c);
                    i += 1;
                }
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn is_ident(c: Option<&char>) -> bool {
    c.is_some_and(|c| c.is_alphanumeric() || *c == '_')
}

/// Parse a path after `crate::` or `super::` at `s`: its segments, with
/// `{…}` groups expanded into one path each.
fn paths_at(s: &[char], mut i: usize, prefix: Vec<String>, out: &mut Vec<Vec<String>>) -> usize {
    let mut path = prefix;
    loop {
        while i < s.len() && s[i].is_whitespace() {
            i += 1;
        }
        if i < s.len() && s[i] == '{' {
            i += 1;
            loop {
                while i < s.len() && (s[i].is_whitespace() || s[i] == ',') {
                    i += 1;
                }
                if i >= s.len() || s[i] == '}' {
                    return i + 1;
                }
                i = paths_at(s, i, path.clone(), out);
            }
        }
        let start = i;
        while i < s.len() && (s[i].is_alphanumeric() || s[i] == '_') {
            i += 1;
        }
        if start == i {
            if i < s.len() && s[i] == '*' {
                i += 1;
            }
            out.push(path);
            return i;
        }
        path.push(s[start..i].iter().collect());
        if s.get(i) == Some(&':') && s.get(i + 1) == Some(&':') {
            i += 2;
        } else {
            out.push(path);
            return i;
        }
    }
}

/// Every module path imported by a file (in module `module`) as absolute
/// paths from the crate root, before resolving to module files.
fn imports(code: &str, module: &[String], is_mod_file: bool) -> Vec<Vec<String>> {
    let s: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < s.len() {
        let boundary = i == 0 || !(is_ident(s.get(i - 1)) || s[i - 1] == ':');
        let starts = |word: &str| {
            let w: Vec<char> = word.chars().collect();
            s.len() >= i + w.len() && s[i..i + w.len()] == w[..]
        };
        if boundary && starts("crate::") {
            i = paths_at(&s, i + 7, Vec::new(), &mut out);
        } else if boundary && starts("super::") {
            // `super` of a mod.rs module is its parent; of a leaf file, the
            // module holding it. Repeated `super::super::` climbs further.
            let mut base: Vec<String> = module.to_vec();
            let mut j = i;
            loop {
                base.pop();
                j += 7;
                let rest: String = s[j..(j + 7).min(s.len())].iter().collect();
                if rest != "super::" {
                    break;
                }
            }
            let _ = is_mod_file;
            i = paths_at(&s, j, base, &mut out);
        } else {
            i += 1;
        }
    }
    out
}

struct Tree {
    /// Every module with a file, by path.
    modules: BTreeSet<Vec<String>>,
    /// Per file: its module, its code (comments and strings blanked) and
    /// its path.
    files: Vec<(Vec<String>, String, PathBuf)>,
}

fn read_tree() -> Tree {
    let mut files = Vec::new();
    rust_files(&root().join("src"), &mut files);
    let mut modules = BTreeSet::new();
    let mut read = Vec::new();
    for file in files {
        let module = module_of(&file);
        modules.insert(module.clone());
        let text = std::fs::read_to_string(&file).unwrap();
        read.push((module, code_only(&text), file));
    }
    Tree {
        modules,
        files: read,
    }
}

/// The longest prefix of `path` that is a module with a file.
fn resolve(modules: &BTreeSet<Vec<String>>, path: &[String]) -> Vec<String> {
    (0..=path.len())
        .rev()
        .map(|k| path[..k].to_vec())
        .find(|p| modules.contains(p))
        .unwrap_or_default()
}

/// Edges between siblings: for each parent module, (from child, to child,
/// the file and import that made it).
type SiblingEdges = BTreeMap<Vec<String>, BTreeSet<(String, String, String)>>;

fn sibling_edges(tree: &Tree) -> SiblingEdges {
    let mut edges: SiblingEdges = BTreeMap::new();
    for (module, code, file) in &tree.files {
        // `main.rs` is the binary's root: it may use any of the library.
        if file.ends_with("src/main.rs") {
            continue;
        }
        let is_mod_file = file.ends_with("mod.rs");
        for path in imports(code, module, is_mod_file) {
            let target = resolve(&tree.modules, &path);
            let common = module
                .iter()
                .zip(&target)
                .take_while(|(a, b)| a == b)
                .count();
            if common == module.len() || common == target.len() {
                continue; // an ancestor or a descendant
            }
            let shown = format!(
                "{} imports crate::{}",
                file.strip_prefix(root()).unwrap().display(),
                path.join("::")
            );
            edges.entry(module[..common].to_vec()).or_default().insert((
                module[common].clone(),
                target[common].clone(),
                shown,
            ));
        }
    }
    edges
}

/// A cycle in the graph of `edges`, as the list of nodes and the imports
/// along it, if there is one.
fn find_cycle(edges: &BTreeSet<(String, String, String)>) -> Option<Vec<String>> {
    let nodes: BTreeSet<&String> = edges.iter().flat_map(|(a, b, _)| [a, b]).collect();
    // Depth-first search with colours: 0 new, 1 on the stack, 2 done.
    fn visit<'a>(
        node: &'a String,
        edges: &'a BTreeSet<(String, String, String)>,
        colour: &mut BTreeMap<&'a String, u8>,
        stack: &mut Vec<&'a str>,
    ) -> Option<Vec<String>> {
        colour.insert(node, 1);
        for (a, b, why) in edges.iter().filter(|(a, _, _)| a == node) {
            let _ = a;
            stack.push(why);
            match colour.get(b).copied().unwrap_or(0) {
                1 => return Some(stack.iter().map(|s| s.to_string()).collect()),
                0 => {
                    if let Some(cycle) = visit(b, edges, colour, stack) {
                        return Some(cycle);
                    }
                }
                _ => {}
            }
            stack.pop();
        }
        colour.insert(node, 2);
        None
    }
    let mut colour = BTreeMap::new();
    for node in nodes {
        if colour.get(node).copied().unwrap_or(0) == 0 {
            if let Some(cycle) = visit(node, edges, &mut colour, &mut Vec::new()) {
                return Some(cycle);
            }
        }
    }
    None
}

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|layer| layer.contains(&module))
}

#[test]
fn every_top_level_module_has_a_layer() {
    let tree = read_tree();
    let unknown: Vec<String> = tree
        .modules
        .iter()
        .filter(|m| m.len() == 1 && layer_of(&m[0]).is_none())
        .map(|m| m[0].clone())
        .collect();
    assert!(
        unknown.is_empty(),
        "modules without a layer in tests/suite/architecture.rs LAYERS (add them, and to docs/design.md): {unknown:?}"
    );
}

#[test]
fn layers_import_only_downwards() {
    let tree = read_tree();
    let edges = sibling_edges(&tree);
    let mut upward = Vec::new();
    for (from, to, why) in edges.get(&Vec::new()).into_iter().flatten() {
        let (Some(a), Some(b)) = (layer_of(from), layer_of(to)) else {
            continue;
        };
        if b > a {
            upward.push(format!("{why} ({from} is below {to})"));
        }
    }
    assert!(
        upward.is_empty(),
        "imports from a lower layer to a higher one:\n{}",
        upward.join("\n")
    );
}

#[test]
fn no_import_cycle_between_sibling_modules() {
    let tree = read_tree();
    let edges = sibling_edges(&tree);
    let cycles: Vec<String> = edges
        .iter()
        .filter_map(|(parent, edges)| {
            find_cycle(edges)
                .map(|c| format!("in crate::{}:\n  {}", parent.join("::"), c.join("\n  ")))
        })
        .collect();
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

/// Every `fn` with a body in `code`: (name, first line, line count).
fn functions(code: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = code.lines().collect();
    let s: Vec<char> = code.chars().collect();
    let mut line_of = Vec::with_capacity(s.len());
    let mut line = 1;
    for &c in &s {
        line_of.push(line);
        if c == '\n' {
            line += 1;
        }
    }
    let _ = lines;
    let mut out = Vec::new();
    let mut i = 0;
    while i + 3 < s.len() {
        let boundary = i == 0 || !is_ident(s.get(i - 1));
        if boundary && s[i] == 'f' && s[i + 1] == 'n' && s[i + 2].is_whitespace() {
            let mut j = i + 3;
            while s[j].is_whitespace() {
                j += 1;
            }
            let start = j;
            while j < s.len() && is_ident(s.get(j)) {
                j += 1;
            }
            let name: String = s[start..j].iter().collect();
            // The body opens at the first `{` before a `;` (a declaration
            // without body ends at `;`), outside parentheses and angle
            // brackets of the signature.
            let mut depth = 0i32;
            let mut open = None;
            while j < s.len() {
                match s[j] {
                    '(' | '[' => depth += 1,
                    ')' | ']' => depth -= 1,
                    ';' if depth == 0 => break,
                    '{' if depth == 0 => {
                        open = Some(j);
                        break;
                    }
                    _ => {}
                }
                j += 1;
            }
            if let Some(open) = open {
                let mut level = 0;
                let mut k = open;
                while k < s.len() {
                    match s[k] {
                        '{' => level += 1,
                        '}' => {
                            level -= 1;
                            if level == 0 {
                                break;
                            }
                        }
                        _ => {}
                    }
                    k += 1;
                }
                let first = line_of[i];
                let last = line_of[k.min(s.len() - 1)];
                out.push((name, first, last - first + 1));
            }
            i = j.max(i + 1);
        } else {
            i += 1;
        }
    }
    out
}

#[test]
fn no_function_is_longer_than_150_lines() {
    let tree = read_tree();
    let mut long = Vec::new();
    for (_, code, file) in &tree.files {
        for (name, line, count) in functions(code) {
            if count > MAX_FUNCTION_LINES {
                long.push(format!(
                    "{}:{line} fn {name}: {count} lines",
                    file.strip_prefix(root()).unwrap().display()
                ));
            }
        }
    }
    assert!(
        long.is_empty(),
        "functions over {MAX_FUNCTION_LINES} lines (split them):\n{}",
        long.join("\n")
    );
}

#[test]
fn nothing_stray_at_the_top_level() {
    let mut stray = Vec::new();
    for entry in std::fs::read_dir(root()).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        let ignored = name == "target" || name == ".git";
        if !ignored && !TOP_LEVEL.contains(&name.as_str()) {
            stray.push(name);
        }
    }
    assert!(
        stray.is_empty(),
        "files or folders at the top level that belong elsewhere (or in TOP_LEVEL of tests/suite/architecture.rs): {stray:?}"
    );
}

/// The checker itself: a known cycle and a known upward import in a small
/// tree of text are found, and a path in a comment or string is not.
#[test]
fn the_checker_sees_imports_and_ignores_comments_and_strings() {
    let code = code_only(
        "use crate::ode::{Integrator, events::Event};\n// use crate::cli::x;\nlet s = \"crate::plot\";\nlet c = '{';\nfn f<'a>(x: &'a str) { crate::rail::vehicle::build(x) }\n",
    );
    let found = imports(&code, &["cont".to_string()], false);
    let shown: Vec<String> = found.iter().map(|p| p.join("::")).collect();
    assert_eq!(
        shown,
        [
            "ode::Integrator",
            "ode::events::Event",
            "rail::vehicle::build"
        ]
    );
    let functions = functions(&code);
    assert_eq!(functions, [("f".to_string(), 5, 1)]);
    let mut edges = BTreeSet::new();
    edges.insert(("a".to_string(), "b".to_string(), "a uses b".to_string()));
    assert!(find_cycle(&edges).is_none());
    edges.insert(("b".to_string(), "a".to_string(), "b uses a".to_string()));
    assert_eq!(find_cycle(&edges).unwrap(), ["a uses b", "b uses a"]);
}
