//! `summary.md`: the figures and the tables of a sweep together, with the configuration and
//! the version that produced them.

use std::fmt::Write as _;
use std::path::Path;

use glissade_cot::crossing::Verdict;
use glissade_cot::stats::ConditionStats;
use glissade_model::{Mode, RunSetup, TerrainKind};

use crate::analysis::{Analysis, PairResult};
use crate::atomic_file::write_atomically;
use crate::error::StudyError;
use crate::figures::{FIGURES, GRANULAR_FIGURE, REGOLITH_PREFIX};
use crate::sweep::RESUME_LOG;
use crate::sweep::config::SweepConfig;
use crate::sweep::traverse_block::traverse_section;

/// `a / b` when both exist and `b` is positive.
fn ratio_of(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if b > 0.0 => Some(a / b),
        _ => None,
    }
}

fn cell(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".to_string(), |x| format!("{x:.digits$}"))
}

/// The transition angles of every compared pair, or its verdict, for the main walking
/// setup; then, when the sweep compares setups, every combination side by side.
fn transition_angles(s: &mut String, analysis: &Analysis) -> Result<(), StudyError> {
    writeln!(
        s,
        "## Transition angles ({} walker, {} joints)\n",
        analysis.main_setup.walker.map_or("-", |w| w.label()),
        analysis.main_setup.actuators
    )?;
    writeln!(
        s,
        "| walking speed (m/s) | mu_s | verdict | alpha* (deg) | direction | bootstrap std (deg) | 95 % interval (deg) | support |"
    )?;
    writeln!(s, "|---|---|---|---|---|---|---|---|")?;
    for p in analysis
        .pairs
        .iter()
        .filter(|p| p.setup == analysis.main_setup)
    {
        match &p.verdict {
            Verdict::Crossings(crossings) => {
                for c in crossings {
                    writeln!(
                        s,
                        "| {} | {} | {} | {:.2} | {:?} | {} | {} .. {} | {:.2} |",
                        p.speed_mps,
                        p.mu_s,
                        p.verdict.label(),
                        c.angle_deg,
                        c.direction,
                        cell(c.std_deg, 2),
                        cell(c.ci95_low_deg, 2),
                        cell(c.ci95_high_deg, 2),
                        c.support
                    )?;
                }
            }
            other => writeln!(
                s,
                "| {} | {} | {} | - | - | - | - | - |",
                p.speed_mps,
                p.mu_s,
                other.label()
            )?,
        }
    }
    combinations(s, analysis)
}

/// The transition angles of the walking setups on the rigid ramp side by side, when the
/// sweep compares walkers or actuators.
fn combinations(s: &mut String, analysis: &Analysis) -> Result<(), StudyError> {
    let mut setups = Vec::new();
    for p in &analysis.pairs {
        if !setups.contains(&p.setup) && p.setup.terrain == TerrainKind::Rigid {
            setups.push(p.setup);
        }
    }
    if setups.len() < 2 {
        return Ok(());
    }
    writeln!(
        s,
        "\n### How the walker and the joint losses move the answer\n\nalpha* (deg) per walker / actuators; the sliding runs of a column are on the same actuators.\n"
    )?;
    side_by_side(s, analysis, &setups, |p| angles(&p.verdict))
}

/// The angles of a verdict, or its name.
fn angles(verdict: &Verdict) -> String {
    match verdict {
        Verdict::Crossings(c) => c
            .iter()
            .map(|x| format!("{:.1}", x.angle_deg))
            .collect::<Vec<_>>()
            .join(", "),
        other => other.label().to_string(),
    }
}

/// The angles of a verdict with their 95 % intervals, or its name.
fn angles_with_intervals(verdict: &Verdict) -> String {
    match verdict {
        Verdict::Crossings(c) => c
            .iter()
            .map(|x| {
                format!(
                    "{:.1} ({} .. {})",
                    x.angle_deg,
                    cell(x.ci95_low_deg, 1),
                    cell(x.ci95_high_deg, 1)
                )
            })
            .collect::<Vec<_>>()
            .join(", "),
        other => other.label().to_string(),
    }
}

/// One row per (speed, mu_s) of the first setup, one column per setup, each cell `show` of
/// that setup's pair.
fn side_by_side(
    s: &mut String,
    analysis: &Analysis,
    setups: &[RunSetup],
    show: impl Fn(&PairResult) -> String,
) -> Result<(), StudyError> {
    let header: Vec<String> = setups.iter().map(|x| x.label()).collect();
    writeln!(s, "| speed (m/s) | mu_s | {} |", header.join(" | "))?;
    writeln!(s, "|---|---|{}", "---|".repeat(setups.len()))?;
    let first_pairs = analysis.pairs.iter().filter(|p| p.setup == setups[0]);
    for first in first_pairs {
        let cells: Vec<String> = setups
            .iter()
            .map(|setup| {
                analysis
                    .pairs
                    .iter()
                    .find(|p| {
                        p.setup == *setup && p.speed_mps == first.speed_mps && p.mu_s == first.mu_s
                    })
                    .map_or("-".to_string(), &show)
            })
            .collect();
        writeln!(
            s,
            "| {} | {} | {} |",
            first.speed_mps,
            first.mu_s,
            cells.join(" | ")
        )?;
    }
    Ok(())
}

/// The regolith block: its transition angles next to the rigid ramp's, the regolith / rigid
/// CoT of every condition, and its figures.
fn regolith_section(s: &mut String, analysis: &Analysis) -> Result<(), StudyError> {
    let Some(regolith) = analysis.regolith_setup else {
        return Ok(());
    };
    let soil = regolith.soil.map_or("", |x| x.label());
    writeln!(s, "## On {soil} regolith, next to the rigid ramp\n")?;
    writeln!(
        s,
        "The main walker and the sliding gait closed loop on deformable {soil} regolith over the same ramps (README, \"Deformable regolith\"). alpha* (deg) with its 95 % bootstrap interval.\n"
    )?;
    side_by_side(s, analysis, &[analysis.main_setup, regolith], |p| {
        angles_with_intervals(&p.verdict)
    })?;
    writeln!(
        s,
        "\nMean CoT on regolith over the mean on the rigid ramp, per condition (`-`: no ok run on one of them).\n"
    )?;
    writeln!(
        s,
        "| mode | slope (deg) | speed (m/s) | mu_s | rigid CoT | regolith CoT | regolith / rigid |"
    )?;
    writeln!(s, "|---|---|---|---|---|---|---|")?;
    let ground_of = |c: &ConditionStats| match c.mode {
        Mode::Walk => c.setup == regolith,
        _ => c.setup == regolith.without_walker(),
    };
    for c in analysis.conditions.iter().filter(|c| ground_of(c)) {
        let rigid_setup = match c.mode {
            Mode::Walk => analysis.main_setup,
            _ => analysis.main_setup.without_walker(),
        };
        let rigid = analysis
            .conditions
            .iter()
            .find(|r| {
                r.mode == c.mode
                    && r.setup == rigid_setup
                    && r.slope_deg == c.slope_deg
                    && r.speed_mps == c.speed_mps
                    && r.mu_s == c.mu_s
            })
            .and_then(|r| r.cot_mean);
        let ratio = ratio_of(c.cot_mean, rigid);
        writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            c.mode,
            c.slope_deg,
            c.speed_mps,
            c.mu_s,
            cell(rigid, 4),
            cell(c.cot_mean, 4),
            cell(ratio, 3)
        )?;
    }
    writeln!(s)?;
    for f in FIGURES {
        writeln!(s, "![{REGOLITH_PREFIX}{f}]({REGOLITH_PREFIX}{f}.png)\n")?;
    }
    Ok(())
}

/// What resumes of this sweep repaired (stale locks taken over, damaged records re-run).
fn resumes(s: &mut String, out: &Path) -> Result<(), StudyError> {
    let Ok(text) = std::fs::read_to_string(out.join(RESUME_LOG)) else {
        return Ok(());
    };
    writeln!(s, "## Resumes\n")?;
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        writeln!(s, "- {line}")?;
    }
    writeln!(s)?;
    Ok(())
}

/// Links to the figures.
fn figures(s: &mut String) -> Result<(), StudyError> {
    writeln!(s, "\n## Figures\n")?;
    for f in FIGURES {
        writeln!(s, "![{f}]({f}.png)\n")?;
    }
    Ok(())
}

/// Granular against rigid sliding CoT, when the sweep replayed runs on the bed.
fn granular_comparison(s: &mut String, analysis: &Analysis) -> Result<(), StudyError> {
    let granular: Vec<_> = analysis
        .conditions
        .iter()
        .filter(|c| c.mode == Mode::SlideGranular)
        .collect();
    if !granular.is_empty() {
        writeln!(s, "![{GRANULAR_FIGURE}]({GRANULAR_FIGURE}.png)\n")?;
        writeln!(
            s,
            "## Granular vs rigid sliding
"
        )?;
        writeln!(
            s,
            "The rigid runs' joint trajectories replayed on the DEM gravel bed (SPEC section 8); CoT from the Cartesian path.\n"
        )?;
        writeln!(
            s,
            "| slope (deg) | mu_s | rigid CoT | gravel CoT | gravel / rigid | gravel ok / failed |"
        )?;
        writeln!(s, "|---|---|---|---|---|---|")?;
        for g in granular {
            let rigid = analysis
                .conditions
                .iter()
                .find(|c| {
                    c.mode == Mode::Slide
                        && c.setup == analysis.main_setup.without_walker()
                        && c.slope_deg == g.slope_deg
                        && c.mu_s == g.mu_s
                })
                .and_then(|c| c.cot_mean);
            let ratio = ratio_of(g.cot_mean, rigid);
            writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} / {} |",
                g.slope_deg,
                g.mu_s,
                cell(rigid, 4),
                cell(g.cot_mean, 4),
                cell(ratio, 3),
                g.n_ok,
                g.n_failed
            )?;
        }
        writeln!(s)?;
    }
    Ok(())
}

/// Every condition's statistics.
fn conditions(s: &mut String, analysis: &Analysis) -> Result<(), StudyError> {
    writeln!(s, "## Conditions\n")?;
    writeln!(
        s,
        "| mode | setup | slope (deg) | speed (m/s) | mu_s | ok | failed | CoT mean | CoT std | 95 % CI |"
    )?;
    writeln!(s, "|---|---|---|---|---|---|---|---|---|---|")?;
    for c in &analysis.conditions {
        writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} .. {} |",
            c.mode,
            c.setup.label(),
            c.slope_deg,
            c.speed_mps,
            c.mu_s,
            c.n_ok,
            c.n_failed,
            cell(c.cot_mean, 4),
            cell(c.cot_std, 4),
            cell(c.cot_ci95_low, 4),
            cell(c.cot_ci95_high, 4)
        )?;
    }
    writeln!(
        s,
        "\nWalking runs carry the scenario's default torso friction (mu_s 0.6); it plays no part in walking.\n"
    )?;
    Ok(())
}

/// Writes `summary.md` into `out`: the transition angles, the figures, the regolith block
/// and the granular comparison (when the sweep has them), the conditions and the
/// configuration.
pub fn write_summary(
    out: &Path,
    config: &SweepConfig,
    analysis: &Analysis,
) -> Result<(), StudyError> {
    let mut s = String::new();
    writeln!(s, "# glissade sweep\n")?;
    writeln!(
        s,
        "glissade {} — {} runs, {} failed (failed runs are counted, never averaged).\n",
        env!("CARGO_PKG_VERSION"),
        analysis.runs,
        analysis.failed
    )?;
    resumes(&mut s, out)?;
    transition_angles(&mut s, analysis)?;
    figures(&mut s)?;
    regolith_section(&mut s, analysis)?;
    granular_comparison(&mut s, analysis)?;
    s += &traverse_section(config, out)?;
    conditions(&mut s, analysis)?;
    writeln!(s, "## Configuration\n\n```toml\n{}```", config.to_toml()?)?;
    write_atomically(&out.join("summary.md"), s.as_bytes())
}
