//! `wetdem liggghts IN.script [--np N] [-var NAME VALUE ...]`: any LIGGGHTS input script, with
//! the `liquidbridge` fix available.

use super::CliResult;
use std::path::PathBuf;
use wetdem::liggghts::{Run, AVAILABLE, INSTALL_HINT, SWITCHES};

#[derive(clap::Args)]
#[command(
    about = "Run a LIGGGHTS input script with the liquid-bridge fix (style `liquidbridge`) available",
    long_about = "Runs IN.script in Debian's LIGGGHTS (in this process, or on N MPI ranks under mpirun \
                  with --np N). LIGGGHTS writes its log and thermo output as usual. -var NAME VALUE \
                  (also --var) defines an index variable, as with the liggghts executable. LIGGGHTS \
                  stops the whole program with exit status 1 at the first error in a script: wetdem \
                  checks the script file and the variables before handing them over.",
    override_usage = "wetdem liggghts IN.script [--np N] [-var NAME VALUE ...]"
)]
pub struct Args {
    /// IN.script, then --np N and -var NAME VALUE in any order.
    #[arg(
        trailing_var_arg = true,
        allow_hyphen_values = true,
        value_name = "IN.script [--np N] [-var NAME VALUE ...]"
    )]
    words: Vec<String>,
}

/// The command line, parsed by hand: LIGGGHTS's `-var` is a one-dash word clap cannot express.
struct Parsed {
    run: Run,
    ranks: Option<usize>,
}

fn parse(words: &[String]) -> Result<Parsed, String> {
    let mut script = None;
    let mut vars = Vec::new();
    let mut ranks = None;
    let mut switches = Vec::new();
    let mut k = 0;
    while k < words.len() {
        let word = words[k].as_str();
        match word {
            "--np" | "-np" => {
                let value = words.get(k + 1).ok_or("--np needs a number of MPI ranks")?;
                let n: usize = value
                    .parse()
                    .map_err(|_| format!("--np {value}: not a whole number"))?;
                if n == 0 {
                    return Err("--np 0: at least one MPI rank is needed".into());
                }
                ranks = Some(n);
                k += 2;
            }
            "-var" | "--var" => {
                let (Some(name), Some(value)) = (words.get(k + 1), words.get(k + 2)) else {
                    return Err(format!("{word} needs a NAME and a VALUE"));
                };
                vars.push((name.clone(), value.clone()));
                k += 3;
            }
            "-in" | "-i" => {
                let file = words.get(k + 1).ok_or("-in needs the input script")?;
                if script.replace(PathBuf::from(file)).is_some() {
                    return Err(format!("a second input script {file}: give one script"));
                }
                k += 2;
            }
            _ if SWITCHES.contains(&word) => {
                let value = words
                    .get(k + 1)
                    .ok_or_else(|| format!("{word} needs a value, as with liggghts"))?;
                switches.push((word.to_string(), value.clone()));
                k += 2;
            }
            _ if word.starts_with('-') => {
                return Err(format!(
                    "unknown option {word} (options: --np N, -var NAME VALUE, -in FILE, -log FILE, -echo STYLE, -screen FILE)"
                ))
            }
            _ if script.is_none() => {
                script = Some(PathBuf::from(word));
                k += 1;
            }
            _ => return Err(format!("a second input script {word}: give one script")),
        }
    }
    let script = script.ok_or(
        "no input script given (wetdem liggghts IN.script [--np N] [-var NAME VALUE ...])",
    )?;
    Ok(Parsed {
        run: Run {
            script,
            vars,
            switches,
        },
        ranks,
    })
}

pub fn run(args: Args) -> CliResult {
    let parsed = parse(&args.words)?;
    if !AVAILABLE {
        return Err(INSTALL_HINT.into());
    }
    match parsed.ranks {
        Some(n) if n > 1 => parsed.run.run_under_mpirun(n)?,
        _ => parsed.run.run_in_process()?,
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn command_line_in_liggghts_conventions() {
        let p = parse(&words("in.pull -var speed 1e-3 --np 2 --var r 2e-3")).unwrap();
        assert_eq!(p.run.script, PathBuf::from("in.pull"));
        assert_eq!(p.ranks, Some(2));
        assert_eq!(
            p.run.vars,
            [
                ("speed".to_string(), "1e-3".to_string()),
                ("r".into(), "2e-3".into())
            ]
        );
        assert_eq!(
            parse(&words("in.a --np x")).err().unwrap(),
            "--np x: not a whole number"
        );
        assert_eq!(
            parse(&words("in.a -var v")).err().unwrap(),
            "-var needs a NAME and a VALUE"
        );
        assert!(parse(&words("in.a in.b"))
            .err()
            .unwrap()
            .contains("second input script in.b"));
        let p = parse(&words("-in in.a -log none -echo screen -screen none")).unwrap();
        assert_eq!(p.run.script, PathBuf::from("in.a"));
        assert_eq!(
            p.run.switches,
            [
                ("-log".to_string(), "none".to_string()),
                ("-echo".into(), "screen".into()),
                ("-screen".into(), "none".into())
            ]
        );
        assert!(parse(&words("-in in.a in.b")).is_err());
        assert!(parse(&words("--np 2"))
            .err()
            .unwrap()
            .starts_with("no input script"));
    }
}
