//! The guide (`docs/`, mdBook) against the code and against itself. Cross-check tier: every
//! chapter is in `SUMMARY.md` and every file `SUMMARY.md` names exists; every relative link of
//! the guide and of the README reaches a file, and its `#anchor` a heading of that file (ids
//! made as mdBook makes them); the CSV columns `csv.md` documents are the columns the service
//! writes, in order; the guide's example materials pass `repose material check`.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use repose::service::{impacts, results};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn guide() -> PathBuf {
    root().join("docs/src")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Files the guide's build writes beside the chapters (`.ci/docs`: `openapi.yaml` rendered).
const GENERATED: [&str; 1] = ["api.html"];

/// The lines of a markdown text outside fenced code blocks.
fn prose(text: &str) -> Vec<&str> {
    let mut fenced = false;
    text.lines()
        .filter(|line| {
            if line.trim_start().starts_with("```") {
                fenced = !fenced;
                return false;
            }
            !fenced
        })
        .collect()
}

/// mdBook's id of a heading: its text without markdown, lower case, spaces as `-`, and only
/// alphanumerics, `-` and `_` kept.
fn heading_id(heading: &str) -> String {
    heading
        .chars()
        .filter_map(|c| {
            if c.is_alphanumeric() || c == '_' || c == '-' {
                Some(c.to_ascii_lowercase())
            } else if c.is_whitespace() {
                Some('-')
            } else {
                None
            }
        })
        .collect()
}

fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    for line in prose(text) {
        let Some(heading) = line.strip_prefix('#') else {
            continue;
        };
        let id = heading_id(heading.trim_start_matches('#').trim());
        let mut unique = id.clone();
        let mut n = 1;
        while seen.contains(&unique) {
            unique = format!("{id}-{n}");
            n += 1;
        }
        seen.insert(unique);
    }
    seen
}

/// The targets of the inline links `[text](target)` of a markdown text, outside code.
fn links(text: &str) -> Vec<String> {
    let mut found = Vec::new();
    for line in prose(text) {
        let mut rest = line;
        while let Some(at) = rest.find("](") {
            let after = &rest[at + 2..];
            let Some(end) = after.find(')') else { break };
            found.push(after[..end].to_string());
            rest = &after[end..];
        }
    }
    found
}

fn chapters() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(guide())
        .expect("docs/src")
        .map(|e| e.expect("an entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_chapter_is_in_the_summary_and_every_entry_exists() {
    let summary = read(&guide().join("SUMMARY.md"));
    let listed: BTreeSet<String> = links(&summary).into_iter().collect();
    for target in &listed {
        assert!(
            guide().join(target).is_file(),
            "SUMMARY.md names {target}, missing"
        );
    }
    for file in chapters() {
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            name == "SUMMARY.md" || listed.contains(&name),
            "{name} is not in SUMMARY.md"
        );
    }
}

/// Checks one relative link from `from`; external links and mail are not followed here.
fn check_link(from: &Path, target: &str) -> Result<(), String> {
    if target.contains("://") || target.starts_with("mailto:") {
        return Ok(());
    }
    let (file, anchor) = target.split_once('#').unwrap_or((target, ""));
    let path = if file.is_empty() {
        from.to_path_buf()
    } else {
        from.parent().unwrap().join(file)
    };
    if GENERATED.contains(&file) && from.starts_with(guide()) {
        return Ok(());
    }
    if !path.exists() {
        return Err(format!(
            "{}: link to {target}: no such file",
            from.display()
        ));
    }
    if !anchor.is_empty() && !anchors(&read(&path)).contains(anchor) {
        return Err(format!(
            "{}: link to {target}: no such heading",
            from.display()
        ));
    }
    Ok(())
}

#[test]
fn every_link_of_the_guide_and_the_readme_resolves() {
    let mut files = chapters();
    files.push(root().join("README.md"));
    let mut broken = Vec::new();
    let mut count = 0;
    for file in &files {
        for target in links(&read(file)) {
            count += 1;
            if let Err(e) = check_link(file, &target) {
                broken.push(e);
            }
        }
    }
    assert!(
        count > 50,
        "only {count} links found: is the parser reading the files?"
    );
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn the_link_checker_sees_a_broken_anchor_and_a_missing_file() {
    let from = guide().join("csv.md");
    assert!(check_link(&from, "calibration.md#is-it-an-answer").is_ok());
    assert!(check_link(&from, "calibration.md#no-such-heading").is_err());
    assert!(check_link(&from, "no-such-chapter.md").is_err());
    assert_eq!(
        heading_id("Generated stones (`repose::mesh::generate_stone`)"),
        "generated-stones-reposemeshgenerate_stone"
    );
}

/// The first cells of the tables under the heading `## {section}` of `csv.md`: each cell's
/// backticked names, `a_1_x` to `a_8_x` expanded.
fn documented_columns(section: &str) -> Vec<String> {
    let text = read(&guide().join("csv.md"));
    let start = text
        .find(&format!("\n## {section}\n"))
        .unwrap_or_else(|| panic!("csv.md has no section {section}"));
    let body = &text[start + section.len() + 5..];
    let body = &body[..body.find("\n## ").unwrap_or(body.len())];
    let mut columns = Vec::new();
    for line in body.lines().filter(|l| l.starts_with("| `")) {
        let first = line.split('|').nth(1).unwrap();
        let names: Vec<&str> = first.split('`').skip(1).step_by(2).collect();
        if first.contains(" to ") && names.len() == 2 {
            let (from, to) = (names[0], names[1]);
            let (head, tail) = from.split_once("_1_").expect("a range from _1_");
            let last: u32 = to[head.len() + 1..to.len() - tail.len() - 1]
                .parse()
                .expect("a range's last index");
            columns.extend((1..=last).map(|d| format!("{head}_{d}_{tail}")));
        } else {
            columns.extend(names.iter().map(|n| n.to_string()));
        }
    }
    columns
}

fn header(csv: &str) -> Vec<String> {
    csv.lines()
        .next()
        .expect("a header row")
        .split(',')
        .map(String::from)
        .collect()
}

#[test]
fn csv_md_documents_the_columns_the_service_writes() {
    let runs = header(&results::runs_csv(&[]).unwrap());
    assert_eq!(documented_columns("runs.csv"), runs);
    let summary = header(&results::summary_csv(&[], None).unwrap());
    assert_eq!(documented_columns("summary.csv"), summary);
    assert_eq!(documented_columns("impacts.csv"), impacts::IMPACTS_COLUMNS);
    let pendulum = header(&impacts::pendulum_summary_csv(&[]).unwrap());
    assert_eq!(
        documented_columns("summary.csv of a pendulum job"),
        pendulum
    );
}

/// The JSON blocks of a chapter that hold a material (`"schema_version"`).
fn material_blocks(chapter: &str) -> Vec<String> {
    let text = read(&guide().join(chapter));
    text.split("```json\n")
        .skip(1)
        .filter_map(|block| block.split("```").next())
        .filter(|block| block.contains("\"schema_version\""))
        .map(String::from)
        .collect()
}

#[test]
fn the_guide_s_example_materials_pass_the_check() {
    let mut blocks = material_blocks("materials.md");
    blocks.extend(material_blocks("your-material.md"));
    assert!(blocks.len() >= 2, "the example materials were not found");
    for block in blocks {
        let (report, material) = repose::material::check(&block);
        assert!(
            report.valid && material.is_some(),
            "{:?}\n{block}",
            report.errors
        );
    }
}
