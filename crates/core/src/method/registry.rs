//! The registry: every render method by name, in the order `--help` and the page list
//! them. Adding a method is its own file (an implementation of [`Method`]) and one row
//! here; the settings table takes its choices of `--method` from these rows, and the
//! tests render every row.

use super::jensen::Jensen;
use super::pathtrace::Pathtrace;
use super::seed::{Seed, SeedAsWritten};
use super::sppm::Sppm;
use super::Method;
use crate::settings::MethodName;

/// Every method.
pub static METHODS: [&dyn Method; 5] = [&Jensen, &Seed, &SeedAsWritten, &Pathtrace, &Sppm];

/// The method a scene renders with when it names none.
pub const DEFAULT: MethodName = super::jensen::NAME;

/// The method registered as `name`.
///
/// # Panics
///
/// When `name` was not made from a row of the registry: names come from
/// [`parse`] (the settings table parses `--method` and the scene file's `method`
/// through it) and from the rows themselves, so an unregistered name is a bug.
pub fn get(name: MethodName) -> &'static dyn Method {
    METHODS
        .iter()
        .copied()
        .find(|m| m.name() == name)
        .unwrap_or_else(|| panic!("no method named {name} is registered"))
}

/// The registered method called `s`, if any.
pub fn parse(s: &str) -> Option<MethodName> {
    METHODS.iter().map(|m| m.name()).find(|n| n.name() == s)
}

/// The registered name `s`, for a program that names a method it knows is registered
/// (the settings table, tests, examples).
///
/// # Panics
///
/// When no method is registered as `s`.
pub fn named(s: &str) -> MethodName {
    parse(s).unwrap_or_else(|| panic!("no method named {s} is registered"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_is_registered_once() {
        for m in METHODS {
            let n = m.name();
            assert_eq!(METHODS.iter().filter(|o| o.name() == n).count(), 1, "{n}");
            assert_eq!(get(n).name(), n);
            assert_eq!(parse(n.name()), Some(n));
        }
        assert_eq!(parse("no-such-method"), None);
    }
}
