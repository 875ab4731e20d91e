//! The engine's layering (the crate docs and docs/index.md state it): every top-level module
//! imports only modules below it in [`LAYERS`]. Code under `#[cfg(test)]` (an inline item or a
//! test-only module file and everything below it) may import anything.
//!
//! The source is read as text: comments and literals are blanked out, the module tree is walked
//! from `lib.rs` along its `mod` declarations, and every `crate::…` path, and every `super::…`
//! path that climbs to the crate root, is mapped to the top-level module it names (names the
//! crate root re-exports, such as `Error`, map to the module they come from).

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

/// The engine's top-level modules, bottom up: each may import only the modules before it.
const LAYERS: &[&str] = &[
    "error",
    "interrupt",
    "snapshot",
    "seeding",
    "geometry",
    "info",
    "flight",
    "planner",
    "scenario",
    "world",
    "observation",
    "policies",
    "batch",
];

#[test]
fn every_module_imports_only_modules_below_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let problems = layering_problems(&src);
    assert!(
        problems.is_empty(),
        "layering ({}):\n{}",
        LAYERS.join(" → "),
        problems.join("\n")
    );
}

/// The checker on a small crate of its own: it must flag an upward import in code (`use` and a
/// path in an expression) and through `super::`, and nothing in comments, literals or test code.
#[test]
fn the_checker_flags_upward_imports_and_only_them() {
    let dir = std::env::temp_dir().join(format!("rust_core_layering_{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    let files = [
        (
            "lib.rs",
            format!(
                "{}\npub use error::{{Error, Result}};\n",
                LAYERS
                    .iter()
                    .map(|m| format!("pub mod {m};\n"))
                    .collect::<String>()
            ),
        ),
        (
            "info/mod.rs",
            "mod sensor;\n#[cfg(test)]\nmod tests;\n".to_string(),
        ),
        (
            "info/sensor.rs",
            concat!(
                "use crate::{snapshot, Error};\n",
                "// use crate::world::World;\n",
                "/* crate::batch /* nested */ crate::batch */\n",
                "const S: &str = \"crate::policies\"; const R: &str = r#\"crate::world\"#;\n",
                "const C: char = '{'; fn f<'a>(x: &'a str) -> &'a str { x }\n",
                "fn g() { let _ = crate::scenario::MAX_UAVS; }\n",
                "#[cfg(test)]\nmod inline { use crate::batch::BatchTeams; fn h() { {} } }\n",
                "use super::super::world::World;\n",
            )
            .to_string(),
        ),
        (
            "info/tests.rs",
            "use crate::batch::BatchTeams;\n".to_string(),
        ),
        ("world/mod.rs", "use crate::info::Belief;\n".to_string()),
    ];
    for (path, text) in &files {
        let path = dir.join(path);
        fs::create_dir_all(path.parent().expect("a file of the fixture has a folder"))
            .expect("the temporary folder is writable");
        fs::write(&path, text).expect("the temporary folder is writable");
    }
    for module in LAYERS.iter().filter(|m| !["info", "world"].contains(m)) {
        fs::write(dir.join(format!("{module}.rs")), "").expect("the temporary folder is writable");
    }
    let problems = layering_problems(&dir);
    fs::remove_dir_all(&dir).expect("the fixture can be removed");
    let flagged: Vec<(&str, &str)> = problems
        .iter()
        .map(|p| {
            let (place, _) = p.split_once(": ").expect("a problem names its place");
            let target = p.split('`').nth(3).expect("a problem names both modules");
            (place, target)
        })
        .collect();
    assert_eq!(
        flagged,
        [
            ("info/sensor.rs:6", "scenario"),
            ("info/sensor.rs:9", "world")
        ],
        "{problems:#?}"
    );
}

/// Every upward import under `src` (a crate's `src` folder), and every module or name the check
/// cannot place, one line each: `file:line: `from` imports `to`, which is above it`.
fn layering_problems(src: &Path) -> Vec<String> {
    let lib = read(&src.join("lib.rs"));
    let code = blank(&lib);
    let declared: Vec<String> = mod_declarations(&lib, &code, &[])
        .into_iter()
        .map(|m| m.name)
        .collect();
    let mut problems = Vec::new();
    let mut listed: Vec<&str> = LAYERS.to_vec();
    listed.sort_unstable();
    let mut modules: Vec<&str> = declared.iter().map(String::as_str).collect();
    modules.sort_unstable();
    if listed != modules {
        problems.push(format!(
            "lib.rs declares the modules {modules:?}, the layers list {listed:?}"
        ));
    }
    let reexports = root_reexports(&code);
    let mut files = Vec::new();
    walk(
        &src.join("lib.rs"),
        &[],
        false,
        false,
        &mut files,
        &mut problems,
    );
    for path in rust_files(src) {
        if files.iter().all(|f| f.path != path) {
            problems.push(format!("{}: not in the module tree", path.display()));
        }
    }
    for file in &files {
        if file.test_only || file.modules.is_empty() {
            continue;
        }
        let from = file.modules[0].as_str();
        let text = read(&file.path);
        let code = blank(&text);
        let test = test_regions(&code);
        for (offset, name) in root_references(&code, file.modules.len()) {
            if test.iter().any(|r| r.contains(&offset)) {
                continue;
            }
            let to = reexports.get(&name).map_or(name.as_str(), String::as_str);
            let line = 1 + code[..offset].iter().filter(|&&b| b == b'\n').count();
            let shown = file.path.strip_prefix(src).unwrap_or(&file.path);
            let place = format!("{}:{line}", shown.display());
            match (layer(from), layer(to)) {
                (Some(a), Some(b)) if b > a => problems.push(format!(
                    "{place}: `{from}` imports `{to}`, which is above it"
                )),
                (Some(_), Some(_)) => {}
                _ => problems.push(format!(
                    "{place}: `{from}` names `crate::{name}`, not a module in the layers list"
                )),
            }
        }
    }
    problems
}

/// Every `.rs` file under `folder`.
fn rust_files(folder: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let entries =
        fs::read_dir(folder).unwrap_or_else(|e| panic!("cannot list {}: {e}", folder.display()));
    for entry in entries {
        let path = entry.expect("a folder entry can be read").path();
        if path.is_dir() {
            found.extend(rust_files(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            found.push(path);
        }
    }
    found
}

fn layer(module: &str) -> Option<usize> {
    LAYERS.iter().position(|m| *m == module)
}

fn read(path: &Path) -> Vec<u8> {
    fs::read(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// One source file of the module tree.
struct SourceFile {
    path: PathBuf,
    /// Its module path (`["world", "state"]`); empty for `lib.rs`.
    modules: Vec<String>,
    /// Declared under `#[cfg(test)]`, or below such a module.
    test_only: bool,
}

/// Adds `path` and the files of its submodules to `files`. A file loaded through
/// `#[path = "…"]` (`by_path`) is, like a `mod.rs`, the folder of its submodules.
fn walk(
    path: &Path,
    modules: &[String],
    test_only: bool,
    by_path: bool,
    files: &mut Vec<SourceFile>,
    problems: &mut Vec<String>,
) {
    let text = read(path);
    let code = blank(&text);
    let test = test_regions(&code);
    let folder = path.parent().expect("a source file has a folder");
    let is_mod_rs =
        modules.is_empty() || by_path || path.file_name().is_some_and(|n| n == "mod.rs");
    let children = if is_mod_rs {
        folder.to_path_buf()
    } else {
        folder.join(path.file_stem().expect("a source file has a name"))
    };
    for decl in mod_declarations(&text, &code, &test) {
        let candidates = match &decl.path {
            Some(explicit) => vec![folder.join(explicit)],
            None => vec![
                children.join(format!("{}.rs", decl.name)),
                children.join(&decl.name).join("mod.rs"),
            ],
        };
        let Some(child) = candidates.into_iter().find(|c| c.is_file()) else {
            problems.push(format!(
                "{}: no file for `mod {};`",
                path.display(),
                decl.name
            ));
            continue;
        };
        let mut child_modules = modules.to_vec();
        child_modules.push(decl.name.clone());
        walk(
            &child,
            &child_modules,
            test_only || decl.test_only,
            decl.path.is_some(),
            files,
            problems,
        );
    }
    files.push(SourceFile {
        path: path.to_path_buf(),
        modules: modules.to_vec(),
        test_only,
    });
}

/// A `mod name;` declaration.
struct ModDeclaration {
    name: String,
    /// The file a `#[path = "…"]` attribute names, relative to the declaring file's folder.
    path: Option<String>,
    test_only: bool,
}

/// The `mod name;` declarations of a file (inline `mod name { … }` blocks are part of the file).
fn mod_declarations(
    text: &[u8],
    code: &[u8],
    test: &[std::ops::Range<usize>],
) -> Vec<ModDeclaration> {
    let mut found = Vec::new();
    let mut pending_path: Option<String> = None;
    let mut i = 0;
    while i < code.len() {
        if code[i..].starts_with(b"#[path") {
            // The literal is blanked in `code`; read it from the text.
            let end = i + code[i..]
                .iter()
                .position(|&b| b == b']')
                .expect("an attribute is closed");
            let attribute = String::from_utf8_lossy(&text[i..end]);
            pending_path = attribute.split('"').nth(1).map(str::to_string);
            i = end;
        } else if word_at(code, i, b"mod") {
            let mut j = skip_space(code, i + 3);
            let start = j;
            while j < code.len() && is_ident(code[j]) {
                j += 1;
            }
            let name = String::from_utf8_lossy(&code[start..j]).into_owned();
            j = skip_space(code, j);
            if code.get(j) == Some(&b';') && !name.is_empty() {
                found.push(ModDeclaration {
                    name,
                    path: pending_path.take(),
                    test_only: test.iter().any(|r| r.contains(&i)),
                });
            }
            i = j;
        } else {
            i += 1;
        }
    }
    found
}

/// Names the crate root re-exports (`pub use error::{Error, Result};`) → their module.
fn root_reexports(code: &[u8]) -> BTreeMap<String, String> {
    let text = String::from_utf8_lossy(code);
    let mut map = BTreeMap::new();
    for statement in text.split(';') {
        let Some(rest) = statement.trim().strip_prefix("pub use ") else {
            continue;
        };
        let Some((module, names)) = rest.split_once("::") else {
            continue;
        };
        for name in names
            .trim_matches(|c| c == '{' || c == '}' || c == ' ')
            .split(',')
        {
            let name = name.trim().rsplit("::").next().unwrap_or_default();
            if !name.is_empty() {
                map.insert(name.to_string(), module.trim().to_string());
            }
        }
    }
    map
}

/// Every top-level name a path reaches from the crate root, with its offset: `crate::a::…`,
/// `crate::{a, b::c}`, and `super::…::a` in a file `depth` modules deep when the `super`s
/// climb to the root (inline modules are not counted; the engine's are all test code).
fn root_references(code: &[u8], depth: usize) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    let mut i = 0;
    while i < code.len() {
        let start = i;
        let mut j = i;
        let mut supers = 0;
        let at_root = if word_at(code, i, b"crate") {
            j = i + 5;
            true
        } else {
            while word_at(code, j, b"super") {
                supers += 1;
                j = skip_space(code, j + 5);
                if code[j..].starts_with(b"::") {
                    j = skip_space(code, j + 2);
                }
            }
            supers > 0 && supers == depth
        };
        if !at_root {
            i = if supers > 0 { j } else { i + 1 };
            continue;
        }
        if supers == 0 {
            j = skip_space(code, j);
            if !code[j..].starts_with(b"::") {
                i = j;
                continue;
            }
            j = skip_space(code, j + 2);
        }
        if code.get(j) == Some(&b'{') {
            let end = matching(code, j);
            for element in split_top_level(&code[j + 1..end]) {
                let name = leading_ident(element);
                if !name.is_empty() && name != "self" {
                    found.push((start, name));
                }
            }
            i = end;
        } else {
            let name = leading_ident(&code[j..]);
            i = j + name.len().max(1);
            found.push((start, name));
        }
    }
    found
}

/// Byte ranges of the items under `#[cfg(test)]`: the attribute through the item's closing `}`
/// or `;`.
fn test_regions(code: &[u8]) -> Vec<std::ops::Range<usize>> {
    let mut regions = Vec::new();
    let mut i = 0;
    while let Some(at) = find(code, i, b"#[cfg(test)]") {
        let mut j = at;
        let mut depth = 0usize;
        let end = loop {
            match code.get(j) {
                None => break code.len(),
                Some(b'(' | b'[') => depth += 1,
                Some(b')' | b']') => depth = depth.saturating_sub(1),
                Some(b';') if depth == 0 => break j + 1,
                Some(b'{') if depth == 0 => break matching(code, j) + 1,
                _ => {}
            }
            j += 1;
        };
        regions.push(at..end);
        i = end;
    }
    regions
}

/// `code` with comments, string and character literals replaced by spaces (line breaks kept, so
/// offsets and line numbers stay those of the file).
fn blank(text: &[u8]) -> Vec<u8> {
    let mut out = text.to_vec();
    let clear = |out: &mut Vec<u8>, range: std::ops::Range<usize>| {
        for b in &mut out[range] {
            if *b != b'\n' {
                *b = b' ';
            }
        }
    };
    let mut i = 0;
    while i < text.len() {
        let rest = &text[i..];
        let after_ident = i > 0 && is_ident(text[i - 1]);
        if rest.starts_with(b"//") {
            let end = find(text, i, b"\n").unwrap_or(text.len());
            clear(&mut out, i..end);
            i = end;
        } else if rest.starts_with(b"/*") {
            let mut depth = 0;
            let mut j = i;
            while j < text.len() {
                if text[j..].starts_with(b"/*") {
                    depth += 1;
                    j += 2;
                } else if text[j..].starts_with(b"*/") {
                    depth -= 1;
                    j += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    j += 1;
                }
            }
            clear(&mut out, i..j);
            i = j;
        } else if !after_ident && (rest.starts_with(b"r#") || rest.starts_with(b"r\"")) {
            let hashes = rest[1..].iter().take_while(|&&b| b == b'#').count();
            if rest.get(1 + hashes) != Some(&b'"') {
                i += 1;
                continue;
            }
            let mut close = vec![b'"'];
            close.extend(std::iter::repeat_n(b'#', hashes));
            let end = find(text, i + 2 + hashes, &close).map_or(text.len(), |e| e + close.len());
            clear(&mut out, i..end);
            i = end;
        } else if text[i] == b'"' {
            let mut j = i + 1;
            while j < text.len() && text[j] != b'"' {
                j += if text[j] == b'\\' { 2 } else { 1 };
            }
            let end = (j + 1).min(text.len());
            clear(&mut out, i..end);
            i = end;
        } else if text[i] == b'\'' {
            // A character literal ('x', '\n', '\u{7f}') or a lifetime ('a), which stays.
            let end = if rest.get(1) == Some(&b'\\') {
                find(text, i + 3, b"'").map(|e| e + 1)
            } else {
                let width = rest.get(1).map_or(1, |&b| utf8_width(b));
                (rest.get(1 + width) == Some(&b'\'')).then_some(i + 2 + width)
            };
            match end {
                Some(end) => {
                    clear(&mut out, i..end);
                    i = end;
                }
                None => i += 1,
            }
        } else {
            i += 1;
        }
    }
    out
}

fn utf8_width(first: u8) -> usize {
    match first {
        0xF0.. => 4,
        0xE0.. => 3,
        0xC0.. => 2,
        _ => 1,
    }
}

fn is_ident(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// Whether the keyword or identifier `word` stands alone at `i` (not part of a longer name, not
/// `$crate`).
fn word_at(code: &[u8], i: usize, word: &[u8]) -> bool {
    code[i..].starts_with(word)
        && (i == 0 || !(is_ident(code[i - 1]) || code[i - 1] == b'$'))
        && !code.get(i + word.len()).is_some_and(|&b| is_ident(b))
}

fn skip_space(code: &[u8], mut i: usize) -> usize {
    while i < code.len() && code[i].is_ascii_whitespace() {
        i += 1;
    }
    i
}

fn find(code: &[u8], from: usize, needle: &[u8]) -> Option<usize> {
    code.get(from..)?
        .windows(needle.len())
        .position(|w| w == needle)
        .map(|p| from + p)
}

/// The offset of the `}` closing the `{` at `open` (the end of `code` if none).
fn matching(code: &[u8], open: usize) -> usize {
    let mut depth = 0usize;
    for (j, &b) in code.iter().enumerate().skip(open) {
        match b {
            b'{' => depth += 1,
            b'}' => {
                depth -= 1;
                if depth == 0 {
                    return j;
                }
            }
            _ => {}
        }
    }
    code.len()
}

/// The comma-separated elements of a `{…}` group's inside, nested groups left whole.
fn split_top_level(inside: &[u8]) -> Vec<&[u8]> {
    let mut parts = Vec::new();
    let mut depth = 0usize;
    let mut start = 0;
    for (j, &b) in inside.iter().enumerate() {
        match b {
            b'{' => depth += 1,
            b'}' => depth = depth.saturating_sub(1),
            b',' if depth == 0 => {
                parts.push(&inside[start..j]);
                start = j + 1;
            }
            _ => {}
        }
    }
    parts.push(&inside[start..]);
    parts
}

fn leading_ident(code: &[u8]) -> String {
    let code = &code[skip_space(code, 0)..];
    let len = code.iter().take_while(|&&b| is_ident(b)).count();
    String::from_utf8_lossy(&code[..len]).into_owned()
}
