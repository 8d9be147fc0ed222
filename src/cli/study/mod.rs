//! `pneuflutter study MODEL --vary KEY=VALUES [--vary KEY2=VALUES] [--dc LIST]
//! [--criterion floquet|paper|damping] [--friction|--no-friction] [--json] [--out DIR [--resume]]`:
//! the nonlinear flutter boundary over design variants (the paper's Figs 8, 9, 11 studies).
//!
//! KEY is any numeric key of the model file by its dotted path (`structure.fin.rear_modulus_ratio`,
//! `actuator.pwm_frequency_hz`, `structure.missile.masses.1.mass_kg` for the second mass);
//! VALUES a list (`1,0.5,0.2`) or an inclusive range `START:STOP:STEP` (`15:40:5`). Several
//! `--vary` give their Cartesian product, the first varying slowest. Every variant is the model
//! file with those keys set, validated like a model file (an error names the variant and the
//! key). Each variant × DC is one boundary search as `boundary` runs it (DC 0: the vented
//! equilibrium), in parallel with a progress bar; a failed search is a row with its reason, and
//! the command then exits 1 after writing the table. Each row carries the variant's fin bending
//! frequency (the movable fin's first bending on a missile, the first bending otherwise), so a
//! stiffness-tailoring study shows whether it kept the bending frequency (Fig 8), and the fin's
//! lift in its mean deformation at the boundary's stable end (Fig 9: the commanded lift against
//! the flutter velocity; a run at that velocity and DC, its last PWM cycle averaged).
//!
//! With `--out`, rows stream to `study.partial.csv` as they finish ([`partial`]; `--resume`
//! reuses them after an interrupt), and the finished study writes `study.csv`, `study.json`,
//! the flutter velocity against the first key (one curve per DC and value of the second) and,
//! for two keys, a map of the flutter velocity over both per DC (`flutter_map_dc<DC>`).

use std::path::PathBuf;

use anyhow::{Context, Result};
use pneuflutter::limits::num;
use pneuflutter::model::parse;
use pneuflutter::output::{Cell, TextTable};
use pneuflutter::report::plot::Plot;
use pneuflutter::report::write_json;
use pneuflutter::simulate::{DutyCommand, SimulationOptions, options_for_model, simulate};
use pneuflutter::system::AeroelasticSystem;
use rayon::prelude::*;
use serde::Serialize;

use super::boundary::{Criterion, Row, boundary_row, duty_cycles};

mod partial;

/// Most values of one `--vary`, and most boundary searches of one study.
const MAX_VALUES: usize = 1000;
const MAX_SEARCHES: usize = 10_000;

#[derive(clap::Args)]
pub struct Args {
    /// Model file (TOML) with an [actuator] table.
    pub model: PathBuf,
    /// A numeric key by its dotted path and its values: `KEY=V1,V2,…` or `KEY=START:STOP:STEP`
    /// (inclusive); repeat for a product of several keys.
    #[arg(long = "vary", required = true)]
    pub vary: Vec<String>,
    /// Duty cycles, percent, comma-separated (default: the model's duty_cycle_percent).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub dc: Option<Vec<f64>>,
    /// Stability criterion (as `boundary`).
    #[arg(long, value_enum, default_value = "floquet")]
    pub criterion: Criterion,
    /// O-ring friction of Eq 16 with each variant's f1, f2 (paper and damping criteria).
    #[arg(long, overrides_with = "no_friction")]
    pub friction: bool,
    /// No friction (the default).
    #[arg(long, overrides_with = "friction")]
    pub no_friction: bool,
    #[command(flatten)]
    pub range: super::boundary::RangeFlags,
    /// Print the JSON summary on stdout (nothing else).
    #[arg(long)]
    pub json: bool,
    /// Write study.csv, study.json and flutter_vs_<key>.png/.svg here (rows stream to
    /// study.partial.csv as they finish).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Reuse the finished rows of an interrupted study (`--out DIR/study.partial.csv`), when
    /// its model file and options are the same.
    #[arg(long, requires = "out")]
    pub resume: bool,
}

/// One `--vary`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Vary {
    pub key: String,
    pub values: Vec<f64>,
}

/// `KEY=V1,V2` or `KEY=START:STOP:STEP`.
pub(crate) fn parse_vary(s: &str) -> Result<Vary> {
    let (key, values) = s.split_once('=').ok_or_else(|| {
        anyhow::anyhow!("--vary {s}: allowed is KEY=V1,V2,… or KEY=START:STOP:STEP")
    })?;
    let key = key.trim();
    if key.is_empty() || key.split('.').any(|p| p.trim().is_empty()) {
        anyhow::bail!(
            "--vary {s}: the key must be a dotted path such as actuator.pwm_frequency_hz"
        );
    }
    let number = |t: &str| -> Result<f64> {
        let v: f64 = t
            .trim()
            .parse()
            .map_err(|_| anyhow::anyhow!("--vary {s}: `{t}` is not a number"))?;
        if !v.is_finite() {
            anyhow::bail!("--vary {s}: `{t}` is not finite");
        }
        Ok(v)
    };
    let values: Vec<f64> = if values.contains(':') {
        let parts: Vec<&str> = values.split(':').collect();
        let [a, b, step] = parts[..] else {
            anyhow::bail!("--vary {s}: a range is START:STOP:STEP");
        };
        let (a, b, step) = (number(a)?, number(b)?, number(step)?);
        if step == 0.0 || (b - a) * step < 0.0 {
            anyhow::bail!("--vary {s}: the step must be non-zero and lead from START to STOP");
        }
        let n = ((b - a) / step + 1e-9).floor() + 1.0;
        if n > MAX_VALUES as f64 {
            anyhow::bail!(
                "--vary {s}: {} values; the limit is {MAX_VALUES} (each is a boundary search per duty cycle)",
                num(n)
            );
        }
        (0..n as usize).map(|k| a + k as f64 * step).collect()
    } else {
        values.split(',').map(number).collect::<Result<_>>()?
    };
    if values.is_empty() || values.len() > MAX_VALUES {
        anyhow::bail!("--vary {s}: allowed are 1 to {MAX_VALUES} values");
    }
    Ok(Vary {
        key: key.to_string(),
        values,
    })
}

/// Set the dotted `key` of a parsed model file to `value` ([`pneuflutter::model::variant`]).
pub(crate) fn set_key(table: &mut toml::Table, key: &str, value: f64) -> Result<()> {
    Ok(pneuflutter::model::variant::set_number(
        table, key, value, "--vary",
    )?)
}

/// The model of an edited model file `t` (the variant `label` of `path`), validated like a
/// model file; a syntax error names the key, not a line of the rewritten text.
pub(crate) fn variant_model(
    t: &toml::Table,
    path: &std::path::Path,
    label: &str,
) -> Result<pneuflutter::model::Model> {
    let edited = toml::to_string(t).context("cannot write the variant")?;
    parse(&edited, path).map_err(|e| match e {
        // A syntax error's line and column are the variant's text, not the user's file.
        pneuflutter::model::ModelError::Syntax { file, message } => {
            let message = message
                .split_once("): ")
                .filter(|(head, _)| head.starts_with("line "))
                .map_or(message.clone(), |(head, rest)| {
                    let key = head.split_once("(key ").map_or("", |(_, k)| k);
                    format!("key {key}: {rest}")
                });
            anyhow::anyhow!("{}: variant {label}: {message}", file.display())
        }
        other => anyhow::Error::from(other).context(format!("variant {label}")),
    })
}

/// One row: the variant, its boundary at one DC, and its bending frequency.
#[derive(Serialize, Clone)]
pub(crate) struct StudyRow {
    pub variant: serde_json::Map<String, serde_json::Value>,
    #[serde(flatten)]
    pub row: Row,
    pub bending_frequency_hz: Option<f64>,
    /// The fin's piston-theory lift in its mean deformation over the last PWM cycle of a run at
    /// the boundary's stable end, N (the paper's Fig 9 "commanded lift").
    pub lift_n: Option<f64>,
}

/// The fin's lift at the stable end of a boundary (see [`StudyRow::lift_n`]).
fn lift_at_boundary(sys: &AeroelasticSystem, row: &Row) -> Option<f64> {
    let u = row.last_stable_m_s.or(row.flutter_velocity_m_s)?;
    if row.dc_percent == 0.0 {
        return Some(0.0);
    }
    let options = SimulationOptions {
        friction: row.friction,
        ..options_for_model(&sys.model)
    };
    let r = simulate(
        sys,
        u,
        &DutyCommand::step(row.dc_percent / 100.0).ok()?,
        options,
    )
    .ok()?;
    if r.stop.stopped() {
        return None;
    }
    let h = &r.history;
    let period = 1.0 / sys.model.actuator?.pwm_frequency_hz;
    let t_end = *h.time_s.last()?;
    let from = h.time_s.partition_point(|&t| t < t_end - period);
    let xi: Vec<f64> = h
        .modal
        .iter()
        .map(|m| m[from..].iter().sum::<f64>() / (m.len() - from).max(1) as f64)
        .collect();
    sys.fin_lift_n(u, &xi).ok().flatten()
}

#[derive(Serialize)]
struct Summary<'a> {
    model: &'a str,
    criterion: Criterion,
    vary: Vec<&'a str>,
    wall_time_s: f64,
    study: &'a [StudyRow],
}

/// The fin's first bending frequency of a built system, by name.
fn bending_hz(sys: &AeroelasticSystem) -> Option<f64> {
    sys.modal()
        .named(&["movable fin first bending", "first bending"])
        .map(|m| m.frequency_hz)
}

/// One study: the base model file's table, its keys' values, the duty cycles and the criterion.
pub(crate) struct Plan<'a> {
    pub table: &'a toml::Table,
    pub path: &'a std::path::Path,
    pub varies: &'a [Vary],
    pub dcs: &'a [f64],
    pub criterion: Criterion,
    pub friction: bool,
    pub range: super::boundary::RangeFlags,
}

/// The keys' values of variant `k` (the first key varying slowest).
pub(crate) fn variant_values(varies: &[Vary], k: usize) -> Vec<f64> {
    let mut rest = k;
    varies
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let inner: usize = varies[i + 1..].iter().map(|w| w.values.len()).product();
            let x = v.values[rest / inner];
            rest %= inner;
            x
        })
        .collect()
}

/// The variant's keys and values as the JSON row has them.
pub(crate) fn variant_map(
    varies: &[Vary],
    values: &[f64],
) -> serde_json::Map<String, serde_json::Value> {
    varies
        .iter()
        .zip(values)
        .map(|(w, x)| (w.key.clone(), serde_json::json!(x)))
        .collect()
}

/// One variant: its keys' values, its label and its validated model.
pub(crate) type Variant = (Vec<f64>, String, pneuflutter::model::Model);

impl Plan<'_> {
    /// Every variant (the first key varying slowest), validated before anything is computed,
    /// and the search range checked against each.
    pub(crate) fn variants(&self, n_variants: usize) -> Result<Vec<Variant>> {
        let varies = self.varies;
        let mut variants = Vec::with_capacity(n_variants);
        for k in 0..n_variants {
            let mut t = self.table.clone();
            let values = variant_values(varies, k);
            for (v, &x) in varies.iter().zip(&values) {
                set_key(&mut t, &v.key, x)?;
            }
            let label = varies
                .iter()
                .zip(&values)
                .map(|(v, x)| format!("{}={}", v.key, num(*x)))
                .collect::<Vec<_>>()
                .join(", ");
            let model = variant_model(&t, self.path, &label)?;
            variants.push((values, label, model));
        }
        self.range.check(variants.iter().map(|v| &v.2))?;
        Ok(variants)
    }

    /// One row per variant × DC (in that order), computed in parallel; `bar` counts the computed
    /// ones. With a partial stream, its resumed rows are reused and every computed row is
    /// appended to it as it finishes.
    pub(crate) fn rows(
        &self,
        variants: &[Variant],
        bar: &indicatif::ProgressBar,
        partial: Option<&partial::Partial>,
    ) -> Vec<StudyRow> {
        let (varies, friction) = (self.varies, self.friction);
        let systems: Vec<Result<AeroelasticSystem>> = variants
            .par_iter()
            .map(|(_, label, m)| {
                AeroelasticSystem::build(m, Some(0.0)).with_context(|| {
                    format!("variant {label}: cannot build the aeroelastic system")
                })
            })
            .collect();
        let tasks: Vec<(usize, f64)> = (0..variants.len())
            .flat_map(|v| self.dcs.iter().map(move |&d| (v, d)))
            .collect();
        tasks
            .par_iter()
            .map(|&(v, dc)| {
                if let Some(r) = partial.and_then(|p| p.get(v, dc)) {
                    return r;
                }
                let (values, _, model) = &variants[v];
                let (row, bending, lift) = match &systems[v] {
                    Ok(sys) => {
                        let row = boundary_row(
                            sys,
                            dc,
                            self.criterion,
                            friction,
                            &self.range.search(model),
                        );
                        let lift = lift_at_boundary(sys, &row);
                        (row, bending_hz(sys), lift)
                    }
                    Err(e) => (
                        super::boundary::failed_row(dc, friction, e, true),
                        None,
                        None,
                    ),
                };
                bar.inc(1);
                let r = StudyRow {
                    variant: variant_map(varies, values),
                    row,
                    bending_frequency_hz: bending,
                    lift_n: lift,
                };
                if let Some(p) = partial {
                    p.push(v, &r);
                }
                r
            })
            .collect()
    }
}

pub fn run(a: Args) -> Result<()> {
    let base = super::load_model(&a.model)?;
    let spec = base.actuator.ok_or_else(|| {
        anyhow::anyhow!(
            "{}: the model has no [actuator] table; study needs the pneumatic actuator",
            a.model.display()
        )
    })?;
    let varies: Vec<Vary> = a
        .vary
        .iter()
        .map(|s| parse_vary(s))
        .collect::<Result<_>>()?;
    for (i, v) in varies.iter().enumerate() {
        if varies[..i].iter().any(|w| w.key == v.key) {
            anyhow::bail!("--vary {}: the key is varied twice", v.key);
        }
    }
    let dcs = duty_cycles(Some(
        &a.dc
            .clone()
            .unwrap_or(vec![(100.0 * spec.duty_cycle * 1e6).round() / 1e6]),
    ))?;
    let n_variants = varies
        .iter()
        .try_fold(1usize, |n, v| n.checked_mul(v.values.len()))
        .filter(|&n| n.saturating_mul(dcs.len()) <= MAX_SEARCHES)
        .ok_or_else(|| {
            anyhow::anyhow!(
                "--vary: more than {MAX_SEARCHES} boundary searches (variants × duty cycles); each is a series of time-marching runs"
            )
        })?;
    let friction = a.friction && !a.no_friction;
    let text = std::fs::read_to_string(&a.model)
        .with_context(|| format!("cannot read {}", a.model.display()))?;
    let table: toml::Table = text
        .parse()
        .with_context(|| format!("{}: not a TOML table", a.model.display()))?;
    let plan = Plan {
        table: &table,
        path: &a.model,
        varies: &varies,
        dcs: &dcs,
        criterion: a.criterion,
        friction,
        range: a.range,
    };
    let variants = plan.variants(n_variants)?;
    let partial = match &a.out {
        Some(dir) => Some(partial::Partial::open(
            dir,
            partial::key(&plan)?,
            a.resume,
            &varies,
            n_variants,
        )?),
        None => None,
    };
    let resumed = partial.as_ref().map_or(0, |p| p.resumed());
    if a.resume && !a.json {
        eprintln!(
            "resuming: {resumed} finished rows from {}",
            partial
                .as_ref()
                .map_or(String::new(), |p| p.path.display().to_string())
        );
    }
    let bar = super::boundary::progress(
        (n_variants * dcs.len()).saturating_sub(resumed),
        a.json,
        "boundaries",
    );
    bar.set_message(format!("{:?} study", a.criterion).to_lowercase());
    let clock = std::time::Instant::now();
    let rows = plan.rows(&variants, &bar, partial.as_ref());
    bar.finish_and_clear();
    let summary = Summary {
        model: &base.name,
        criterion: a.criterion,
        vary: varies.iter().map(|v| v.key.as_str()).collect(),
        wall_time_s: clock.elapsed().as_secs_f64(),
        study: &rows,
    };
    if let Some(dir) = &a.out {
        write_outputs(dir, &summary, &varies, &dcs)?;
        if let Some(p) = partial {
            p.remove();
        }
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_human(&summary, &varies);
    }
    super::boundary::all_resolved(&a.model, rows.iter().map(|r| &r.row))
}

fn write_outputs(dir: &std::path::Path, s: &Summary, varies: &[Vary], dcs: &[f64]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut columns: Vec<String> = varies.iter().map(|v| v.key.clone()).collect();
    columns.extend(
        [
            "dc_percent",
            "friction",
            "flutter_velocity_m_s",
            "frequency_hz",
            "bending_frequency_hz",
            "lift_n",
            "response_at_boundary",
            "error",
        ]
        .map(String::from),
    );
    let mut table = TextTable::new(columns);
    for r in s.study {
        let mut cells: Vec<Cell> = varies
            .iter()
            .map(|v| Cell::Number(r.variant[&v.key].as_f64()))
            .collect();
        cells.extend([
            Cell::Number(Some(r.row.dc_percent)),
            Cell::Flag(r.row.friction),
            Cell::Number(r.row.flutter_velocity_m_s),
            Cell::Number(r.row.frequency_hz),
            Cell::Number(r.bending_frequency_hz),
            Cell::Number(r.lift_n),
            Cell::Text(r.row.response_at_boundary.clone()),
            Cell::Text(r.row.error.clone()),
        ]);
        table.push(cells);
    }
    table.write_csv(&dir.join("study.csv"))?;
    write_json(&dir.join("study.json"), s)?;
    // Flutter velocity against the first key: one curve per DC (and per value of the second).
    let first = &varies[0];
    let groups: Vec<(String, Vec<(f64, f64)>)> = {
        let seconds: Vec<Option<f64>> = match varies.get(1) {
            Some(v) => v.values.iter().map(|x| Some(*x)).collect(),
            None => vec![None],
        };
        let mut g = Vec::new();
        for &dc in dcs {
            for second in &seconds {
                let pts: Vec<(f64, f64)> = s
                    .study
                    .iter()
                    .filter(|r| r.row.dc_percent == dc)
                    .filter(|r| {
                        second.is_none_or(|x| r.variant[&varies[1].key].as_f64() == Some(x))
                    })
                    .filter_map(|r| {
                        Some((r.variant[&first.key].as_f64()?, r.row.flutter_velocity_m_s?))
                    })
                    .collect();
                let name = match second {
                    Some(x) => format!("DC {dc} %, {}={}", varies[1].key, num(*x)),
                    None => format!("DC {dc} %"),
                };
                g.push((name, pts));
            }
        }
        g
    };
    let safe: String = first
        .key
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    let mut plot = Plot::new(
        &format!("{}: flutter velocity vs {}", s.model, first.key),
        &first.key,
        "flutter_velocity_m_s",
    );
    for (name, pts) in groups {
        if !pts.is_empty() {
            plot = plot.line(&name, pts.clone()).points("", pts);
        }
    }
    plot.write(&dir.join(format!("flutter_vs_{safe}")))?;
    // Two keys: the flutter velocity as a map over both, one per DC.
    if let [x, y] = varies {
        for &dc in dcs {
            let values = y
                .values
                .iter()
                .map(|&b| {
                    x.values
                        .iter()
                        .map(|&a| {
                            s.study
                                .iter()
                                .find(|r| {
                                    r.row.dc_percent == dc
                                        && r.variant[&x.key].as_f64() == Some(a)
                                        && r.variant[&y.key].as_f64() == Some(b)
                                })
                                .and_then(|r| r.row.flutter_velocity_m_s)
                        })
                        .collect()
                })
                .collect();
            pneuflutter::report::heatmap::HeatMap {
                title: format!("{}: flutter velocity (m/s), DC {} %", s.model, num(dc)),
                x_label: x.key.clone(),
                y_label: y.key.clone(),
                value_label: "flutter_velocity_m_s".into(),
                xs: x.values.clone(),
                ys: y.values.clone(),
                values,
            }
            .write(&dir.join(format!("flutter_map_dc{}", num(dc))))?;
        }
    }
    Ok(())
}

fn print_human(s: &Summary, varies: &[Vary]) {
    let keys: Vec<&str> = varies.iter().map(|v| v.key.as_str()).collect();
    println!(
        "{}: {} study over {}",
        s.model,
        format!("{:?}", s.criterion).to_lowercase(),
        keys.join(" × ")
    );
    for r in s.study {
        let label = varies
            .iter()
            .map(|v| {
                format!(
                    "{}={}",
                    v.key,
                    num(r.variant[&v.key].as_f64().unwrap_or(f64::NAN))
                )
            })
            .collect::<Vec<_>>()
            .join(", ");
        let u = r.row.flutter_velocity_m_s.map_or_else(
            || {
                r.row
                    .error
                    .clone()
                    .map_or("none".to_string(), |e| format!("failed: {e}"))
            },
            |u| format!("{u:.1} m/s"),
        );
        let f = r
            .row
            .frequency_hz
            .map_or(String::new(), |f| format!(", {f:.1} Hz"));
        let b = r
            .bending_frequency_hz
            .map_or(String::new(), |b| format!(" (bending {b:.1} Hz)"));
        let l = r
            .lift_n
            .map_or(String::new(), |l| format!(", lift {l:.1} N"));
        println!(
            "  {label}, DC {} %: {u}{f}{l}{b}{}",
            r.row.dc_percent,
            super::boundary::row_note(&r.row)
        );
    }
    println!("{} boundaries in {:.2} s", s.study.len(), s.wall_time_s);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_lists_or_inclusive_ranges() {
        assert_eq!(parse_vary("a.b=1,0.5").unwrap().values, vec![1.0, 0.5]);
        assert_eq!(
            parse_vary("actuator.pwm_frequency_hz=15:40:5")
                .unwrap()
                .values,
            vec![15.0, 20.0, 25.0, 30.0, 35.0, 40.0]
        );
        assert_eq!(
            parse_vary("a.b=1:0:-0.5").unwrap().values,
            vec![1.0, 0.5, 0.0]
        );
        for bad in [
            "a.b",
            "=1",
            "a.b=x",
            "a.b=1:2",
            "a.b=1:2:0",
            "a.b=2:1:1",
            "a..b=1",
            "a.b=0:1e9:1",
        ] {
            assert!(parse_vary(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn keys_are_set_by_their_dotted_path_with_their_type() {
        let mut t: toml::Table = "[a]\nx = 1.5\nn = 3\ns = \"t\"\n[[a.list]]\nm = 2.0\n"
            .parse()
            .unwrap();
        set_key(&mut t, "a.x", 2.0).unwrap();
        set_key(&mut t, "a.n", 4.0).unwrap();
        set_key(&mut t, "a.new", 0.25).unwrap();
        set_key(&mut t, "a.list.0.m", 7.0).unwrap();
        assert_eq!(t["a"]["x"].as_float(), Some(2.0));
        assert_eq!(t["a"]["n"].as_integer(), Some(4));
        assert_eq!(t["a"]["new"].as_float(), Some(0.25));
        assert_eq!(t["a"]["list"][0]["m"].as_float(), Some(7.0));
        assert!(set_key(&mut t, "a.n", 4.5).is_err());
        assert!(set_key(&mut t, "a.s", 1.0).is_err());
        assert!(set_key(&mut t, "b.x", 1.0).is_err());
        assert!(set_key(&mut t, "a.list.3.m", 1.0).is_err());
        assert!(set_key(&mut t, "x", 1.0).is_err());
    }
}
