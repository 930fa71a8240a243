//! How a generator parameter's type appears on the command line.
//!
//! Every parameter flag is declared with the library default (`Params::default().field`) as its
//! clap default, so `--help` shows it and no number is duplicated here. [`Flag`] maps a
//! parameter type to a type clap can parse and display: scalars map to themselves, `[T; 3]`
//! to `x,y,z`, and `Option<usize>` to a number or `auto`.

use std::fmt;
use std::str::FromStr;

/// A parameter type that can be given as a flag value.
pub trait Flag: Sized {
    /// The command-line representation (parsed with `FromStr`, shown with `Display`).
    type Cli: Clone + fmt::Display + FromStr + Send + Sync + 'static;
    /// Parameter value → command-line value (for the default shown in `--help`).
    fn to_cli(self) -> Self::Cli;
    /// Command-line value → parameter value.
    fn from_cli(cli: Self::Cli) -> Self;
}

macro_rules! identity_flag {
    ($($t:ty),*) => {$(
        impl Flag for $t {
            type Cli = $t;
            fn to_cli(self) -> $t {
                self
            }
            fn from_cli(cli: $t) -> $t {
                cli
            }
        }
    )*};
}
identity_flag!(f64, usize, u32, u64, bool);

/// Three comma-separated values, `x,y,z`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triple<T>(pub [T; 3]);

impl<T: fmt::Display> fmt::Display for Triple<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{},{},{}", self.0[0], self.0[1], self.0[2])
    }
}

impl<T: FromStr + Copy> FromStr for Triple<T> {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        let [a, b, c] = parts.as_slice() else {
            return Err(format!("expected three comma-separated values x,y,z, got `{s}`"));
        };
        let parse = |p: &str| p.parse::<T>().map_err(|_| format!("`{p}` is not a valid number"));
        Ok(Triple([parse(a)?, parse(b)?, parse(c)?]))
    }
}

impl<T> Flag for [T; 3]
where
    T: Copy + fmt::Display + FromStr + Send + Sync + 'static,
{
    type Cli = Triple<T>;
    fn to_cli(self) -> Triple<T> {
        Triple(self)
    }
    fn from_cli(cli: Triple<T>) -> Self {
        cli.0
    }
}

/// An optional index: a number, or `auto` to let the generator choose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AutoIndex(pub Option<usize>);

impl fmt::Display for AutoIndex {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(i) => write!(f, "{i}"),
            None => f.write_str("auto"),
        }
    }
}

impl FromStr for AutoIndex {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s.eq_ignore_ascii_case("auto") {
            return Ok(AutoIndex(None));
        }
        s.parse()
            .map(|i| AutoIndex(Some(i)))
            .map_err(|_| format!("expected an index or `auto`, got `{s}`"))
    }
}

impl Flag for Option<usize> {
    type Cli = AutoIndex;
    fn to_cli(self) -> AutoIndex {
        AutoIndex(self)
    }
    fn from_cli(cli: AutoIndex) -> Self {
        cli.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triple_round_trips() {
        let t: Triple<f64> = "1, 2.5,3".parse().unwrap();
        assert_eq!(t, Triple([1.0, 2.5, 3.0]));
        assert_eq!(t.to_string().parse::<Triple<f64>>().unwrap(), t);
        assert!("1,2".parse::<Triple<f64>>().is_err());
        assert!("1,x,2".parse::<Triple<usize>>().is_err());
    }

    #[test]
    fn auto_index() {
        assert_eq!("auto".parse::<AutoIndex>().unwrap(), AutoIndex(None));
        assert_eq!("7".parse::<AutoIndex>().unwrap(), AutoIndex(Some(7)));
        assert!("-1".parse::<AutoIndex>().is_err());
        assert_eq!(AutoIndex(None).to_string(), "auto");
    }
}
