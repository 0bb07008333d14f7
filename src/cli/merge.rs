//! `bifur merge`: join the files of a run cut by `--shard K/N` (maps,
//! sweeps, `critical`, `sensitivity`; `explore`'s cells, which
//! `explore --cells` then traces) into the file the whole run writes —
//! the same records in the same order, the same closing fields, the
//! command line without `--shard` and with the merged output; only the
//! timings differ (the shards' wall times add up).

use super::sensitivity::rank;
use super::sweep::RAMP_FAILURES;
use anyhow::{anyhow, bail, Context, Result};
use bifur::analysis::critical_map::kind_changes;
use bifur::io::analysis::{MapStats, PointStats};
use bifur::io::curve::{CriticalChange, CriticalStats};
use bifur::io::formats;
use bifur::io::results::ResultFile;
use bifur::io::sensitivity::{SensitivityFile, SENSITIVITY_FORMAT};
use bifur::io::shard::Shard;
use clap::Args;
use serde_json::{Map, Value};
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The shard files, every K of one K/N, in any order.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// The merged file.
    #[arg(short, long)]
    pub output: PathBuf,
}

/// One shard file read back.
struct ShardFile {
    path: PathBuf,
    shard: Shard,
    /// The whole file (an object; missing fields index as null).
    value: Value,
}

/// The record array of each format.
fn records_key(format: &str) -> &'static str {
    if format == SENSITIVITY_FORMAT {
        "entries"
    } else if format == formats::EXPLORE {
        "cells"
    } else {
        "points"
    }
}

fn read_shard(path: &Path) -> Result<ShardFile> {
    let text = bifur::io::input::read_text(path, bifur::io::input::DATA_LIMIT)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let value: Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a JSON result file", path.display()))?;
    if !value.is_object() {
        bail!("{}: not a JSON object", path.display());
    }
    let shard = value.get("shard").ok_or_else(|| {
        anyhow!(
            "{}: not a shard (no field 'shard'); merge joins the files of runs with --shard K/N",
            path.display()
        )
    })?;
    let shard: Shard = serde_json::from_value(shard.clone()).with_context(|| {
        format!(
            "{}: field 'shard' is not {{index, count, items}}",
            path.display()
        )
    })?;
    Ok(ShardFile {
        path: path.to_path_buf(),
        shard,
        value,
    })
}

/// The fields before the record array (the header), `shard` among them.
fn header_fields(file: &ShardFile) -> impl Iterator<Item = (&String, &Value)> {
    let key = records_key(file.value["format"].as_str().unwrap_or_default());
    file.value
        .as_object()
        .into_iter()
        .flatten()
        .take_while(move |(name, _)| *name != key)
}

/// The header without `shard`, with `command` as the whole run's.
fn header(file: &ShardFile, output: &Path) -> Map<String, Value> {
    let mut header: Map<String, Value> = header_fields(file)
        .filter(|(name, _)| *name != "shard")
        .map(|(name, value)| (name.clone(), value.clone()))
        .collect();
    if let Some(Value::String(command)) = header.get("command") {
        let whole = whole_command(command, output);
        header.insert("command".into(), whole.into());
    }
    header
}

/// A shard's command line without `--shard K/N` and with `-o OUTPUT`.
fn whole_command(command: &str, output: &Path) -> String {
    let mut words = Vec::new();
    let mut parts = command.split(' ');
    while let Some(word) = parts.next() {
        if word == "--shard" {
            parts.next();
        } else if word.starts_with("--shard=") {
        } else if word == "-o" || word == "--output" {
            words.push(word.to_string());
            parts.next();
            words.push(output.display().to_string());
        } else if word.starts_with("--output=") {
            words.push(format!("--output={}", output.display()));
        } else {
            words.push(word.to_string());
        }
    }
    words.join(" ")
}

/// Check that the files are every shard of one run: the same format, the
/// same count and items, each index once, the same header.
fn check_shards(files: &[ShardFile]) -> Result<()> {
    let first = &files[0];
    let count = first.shard.count;
    let mut seen = vec![None; count];
    for file in files {
        if file.value["format"] != first.value["format"] {
            bail!(
                "{} is a {} file, {} a {} file",
                file.path.display(),
                file.value["format"],
                first.path.display(),
                first.value["format"]
            );
        }
        if file.shard.count != count || file.shard.items != first.shard.items {
            bail!(
                "{} is shard {}/{} of {} items, {} is of {count} shards of {} items: not one run",
                file.path.display(),
                file.shard.index,
                file.shard.count,
                file.shard.items,
                first.path.display(),
                first.shard.items
            );
        }
        if let Some(other) = seen[file.shard.index - 1].replace(&file.path) {
            bail!(
                "{} and {} are both shard {}/{count}",
                other.display(),
                file.path.display(),
                file.shard.index
            );
        }
        for (name, value) in header_fields(first) {
            if name != "shard" && name != "command" && file.value.get(name) != Some(value) {
                bail!(
                    "{} and {} differ in field '{name}': shards of one run share every setting",
                    first.path.display(),
                    file.path.display()
                );
            }
        }
    }
    let missing: Vec<String> = (0..count)
        .filter(|&k| seen[k].is_none())
        .map(|k| format!("{}/{count}", k + 1))
        .collect();
    if !missing.is_empty() {
        bail!("shards missing: {}", missing.join(", "));
    }
    Ok(())
}

/// Every record of every shard, each checked to belong to its shard by
/// `position`, and each shard's count against `expected` where given.
fn gather(
    files: &[ShardFile],
    position: impl Fn(&Value) -> Option<usize>,
    expected: Option<&dyn Fn(&Shard) -> usize>,
) -> Result<Vec<Value>> {
    let mut records = Vec::new();
    for file in files {
        let key = records_key(file.value["format"].as_str().unwrap_or_default());
        let own = file.value[key].as_array().cloned().unwrap_or_default();
        for record in &own {
            let at = position(record).ok_or_else(|| {
                anyhow!(
                    "{}: a record without its position: {record}",
                    file.path.display()
                )
            })?;
            if !file.shard.owns(at) {
                bail!(
                    "{}: item {at} is not shard {}/{}'s",
                    file.path.display(),
                    file.shard.index,
                    file.shard.count
                );
            }
        }
        let wanted = expected.map_or(own.len(), |count| count(&file.shard));
        if own.len() != wanted {
            bail!(
                "{}: {} records where shard {}/{} has {wanted} (stop_reason: {}); rerun that shard",
                file.path.display(),
                own.len(),
                file.shard.index,
                file.shard.count,
                file.value["stop_reason"]
            );
        }
        records.extend(own);
    }
    Ok(records)
}

fn seconds(files: &[ShardFile]) -> f64 {
    files
        .iter()
        .filter_map(|f| f.value["stats"]["seconds"].as_f64())
        .sum()
}

fn threads(files: &[ShardFile]) -> usize {
    files[0].value["stats"]["threads"].as_u64().unwrap_or(0) as usize
}

fn merge_map(files: &[ShardFile], output: &Path) -> Result<(usize, bool)> {
    let columns = files[0].value["values"][1].as_array().map_or(0, Vec::len);
    let key = |r: &Value| -> Option<usize> {
        Some(r["i"].as_u64()? as usize * columns + r["j"].as_u64()? as usize)
    };
    let items = files[0].shard.items;
    let mut records = gather(files, key, Some(&|s| s.owned_count(items)))?;
    records.sort_by_key(|r| key(r));
    let failed = records.iter().filter(|r| r.get("error").is_some()).count();
    let mut file = ResultFile::create(output, &header(&files[0], output), "points")?;
    for record in &records {
        file.push(record)?;
    }
    let total_seconds = seconds(files);
    let complete = failed == 0;
    file.finish(
        &bifur::io::analysis::map_stop_reason(failed, items),
        complete,
        &MapStats {
            cells: records.len(),
            failed,
            seconds: total_seconds,
            cells_per_second: records.len() as f64 / total_seconds,
            threads: threads(files),
        },
    )?;
    Ok((records.len(), complete))
}

fn merge_critical(files: &[ShardFile], output: &Path) -> Result<(usize, bool)> {
    let key = |r: &Value| r["index"].as_u64().map(|i| i as usize);
    let items = files[0].shard.items;
    let mut records = gather(files, key, Some(&|s| s.owned_count(items)))?;
    records.sort_by_key(|r| key(r));
    let failed = records.iter().filter(|r| r.get("error").is_some()).count();
    // As critical: between neighbouring values in order of the value.
    let mut kinds: Vec<(f64, Option<String>)> = records
        .iter()
        .map(|r| {
            let q = r["par2"].as_f64().unwrap_or(f64::NAN);
            (q, r["set_by"].as_str().map(str::to_string))
        })
        .collect();
    kinds.sort_by(|a, b| a.0.total_cmp(&b.0));
    let changes: Vec<CriticalChange> = kind_changes(&kinds)
        .into_iter()
        .map(CriticalChange::from)
        .collect();
    let mut file = ResultFile::create(output, &header(&files[0], output), "points")?;
    for record in &records {
        file.push(record)?;
    }
    file.set_trailer("changes", &changes)?;
    file.finish(
        &bifur::io::curve::critical_stop_reason(failed),
        failed == 0,
        &CriticalStats {
            values: records.len(),
            failed,
            seconds: seconds(files),
            threads: threads(files),
        },
    )?;
    Ok((records.len(), failed == 0))
}

fn merge_sweep(files: &[ShardFile], output: &Path) -> Result<(usize, bool)> {
    for file in files {
        let failures = file.value[RAMP_FAILURES].as_array().map_or(0, Vec::len);
        if file.value["complete"] != true && failures == 0 {
            bail!(
                "{}: shard {}/{} did not finish (stop_reason: {}); rerun it",
                file.path.display(),
                file.shard.index,
                file.shard.count,
                file.value["stop_reason"]
            );
        }
    }
    let ramp = |r: &Value| r["ramp"].as_u64().map(|k| k as usize);
    // A shard's point count is its ramps' (its `complete`, checked above).
    let mut records = gather(files, ramp, None)?;
    // Stable: each ramp's points keep their order.
    records.sort_by_key(|r| ramp(r));
    let mut failures: Vec<(u64, String)> = files
        .iter()
        .flat_map(|f| {
            f.value[RAMP_FAILURES]
                .as_array()
                .cloned()
                .unwrap_or_default()
        })
        .filter_map(|pair| Some((pair[0].as_u64()?, pair[1].as_str()?.to_string())))
        .collect();
    failures.sort_by_key(|(k, _)| *k);
    let errors: Vec<String> = failures.into_iter().map(|(_, e)| e).collect();
    let complete = files.iter().all(|f| f.value["complete"] == true);
    let mut file = ResultFile::create(output, &header(&files[0], output), "points")?;
    for record in &records {
        file.push(record)?;
    }
    let total_seconds = seconds(files);
    file.finish(
        &bifur::io::analysis::sweep_stop_reason(&errors),
        complete,
        &PointStats {
            points: records.len(),
            seconds: Some(total_seconds),
        },
    )?;
    Ok((records.len(), complete))
}

fn merge_sensitivity(files: &[ShardFile], output: &Path) -> Result<(usize, bool)> {
    let items = files[0].shard.items;
    let mut parsed: Vec<SensitivityFile> = Vec::new();
    for file in files {
        let sensitivity: SensitivityFile = serde_json::from_value(file.value.clone())
            .with_context(|| format!("{}: not a bifur.sensitivity/1 file", file.path.display()))?;
        let wanted = file.shard.owned_count(items);
        if sensitivity.entries.len() != wanted {
            bail!(
                "{}: {} entries where shard {}/{} has {wanted}",
                file.path.display(),
                sensitivity.entries.len(),
                file.shard.index,
                file.shard.count
            );
        }
        parsed.push(sensitivity);
    }
    let mut whole = parsed[0].clone();
    whole.command = whole_command(&whole.command, output);
    whole.shard = None;
    whole.entries = parsed.into_iter().flat_map(|f| f.entries).collect();
    rank(&mut whole.entries);
    whole.write(output)?;
    Ok((whole.entries.len(), true))
}

/// Explore shards: their cells joined in grid order into the cells file
/// of the whole exploration, which `explore --cells` traces; no branches
/// yet (the shards trace none).
fn merge_explore(files: &[ShardFile], output: &Path) -> Result<(usize, bool)> {
    let first = &files[0];
    let values: Vec<f64> = first.value["values"]
        .as_array()
        .map(|v| v.iter().filter_map(Value::as_f64).collect())
        .unwrap_or_default();
    let starts = first.value["starts"].as_array().map_or(0, Vec::len);
    let position = |r: &Value| -> Option<usize> {
        let par = r["par"].as_f64()?;
        let value = values.iter().position(|v| *v == par)?;
        Some(value * starts + r["start"].as_u64()? as usize)
    };
    for file in files {
        if file.value["complete"] != true {
            bail!(
                "{}: shard {}/{} was interrupted (complete: false); rerun that shard",
                file.path.display(),
                file.shard.index,
                file.shard.count
            );
        }
    }
    let items = first.shard.items;
    let mut cells = gather(files, position, Some(&|s| s.owned_count(items)))?;
    cells.sort_by_key(|r| position(r));
    // The whole run's header, its cells, then the shard's closing fields.
    let mut whole = header(first, output);
    let count = cells.len();
    whole.insert("cells".into(), Value::Array(cells));
    let closing = first.value.as_object().into_iter().flatten();
    whole.extend(
        closing
            .skip_while(|(name, _)| *name != "cells")
            .skip(1)
            .map(|(name, value)| (name.clone(), value.clone())),
    );
    let text = serde_json::to_string_pretty(&Value::Object(whole))?;
    bifur::io::partial::write_file(output, |file| {
        use std::io::Write;
        file.write_all(text.as_bytes())
    })?;
    Ok((count, true))
}

pub fn run(args: MergeArgs) -> Result<i32> {
    let files = args
        .shards
        .iter()
        .map(|p| read_shard(p))
        .collect::<Result<Vec<_>>>()?;
    check_shards(&files)?;
    let format = files[0].value["format"]
        .as_str()
        .unwrap_or_default()
        .to_string();
    let kind = files[0].value["type"].as_str().unwrap_or_default();
    let output = &args.output;
    let (records, complete) = match format.as_str() {
        f if f == formats::MAP => merge_map(&files, output),
        f if f == formats::SWEEP => merge_sweep(&files, output),
        f if f == formats::CURVE && kind == "critical" => merge_critical(&files, output),
        f if f == SENSITIVITY_FORMAT => merge_sensitivity(&files, output),
        f if f == formats::EXPLORE => merge_explore(&files, output),
        other => bail!(
            "{}: {other} files are not sharded (--shard runs: eigmap, transient, sweep, critical, sensitivity, explore)",
            files[0].path.display()
        ),
    }
    .with_context(|| format!("merging into {} failed", output.display()))?;
    println!(
        "{} shards, {records} records merged into {}{}",
        files.len(),
        output.display(),
        if complete {
            ""
        } else {
            " (incomplete: see stop_reason)"
        }
    );
    Ok(if complete { 0 } else { super::EXIT_PARTIAL })
}
