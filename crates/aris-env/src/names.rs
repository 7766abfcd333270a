//! One way to name an enum: [`named_enum!`](crate::named_enum) writes `ALL`, `NAMES`,
//! `name`, `Display` and `FromStr` from one list of variants and names, and every unknown name
//! is the one error type [`UnknownName`], which names the field, the value and the known names.
//! The workspace's named enums (`Scheme`, `PhaseDesign`, aris-rl's `Algo`, aris-experiment's
//! `Budget` and `FigureId`) all use it.

/// A name that is none of an enum's: `` `field` (value) must be one of a, b, c ``.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{field}` ({value}) {}", self.rule())]
pub struct UnknownName {
    /// The configuration field or command-line option that takes the name.
    pub field: &'static str,
    /// The name given.
    pub value: String,
    /// The known names.
    pub known: &'static [&'static str],
    /// What a name that is no longer one means now, where the enum says so.
    pub hint: Option<&'static str>,
}

impl UnknownName {
    /// The rule the value breaks: `must be one of a, b, c` (and the hint, if any).
    pub fn rule(&self) -> String {
        let mut r = format!("must be one of {}", self.known.join(", "));
        if let Some(h) = self.hint {
            r.push_str("; ");
            r.push_str(h);
        }
        r
    }
}

/// Writes `ALL`, `NAMES`, `const fn name`, `Display` and `FromStr` (error: [`UnknownName`])
/// for a field-less enum from one list of `Variant => "name"` pairs. `field` names the
/// configuration field or option that takes the name; an optional `moved { "old" => "what it
/// is now" }` list explains names that were retired.
#[macro_export]
macro_rules! named_enum {
    (
        $ty:ident, field = $field:literal, { $($variant:ident => $name:literal),+ $(,)? }
        $(, moved { $($old:literal => $hint:literal),+ $(,)? })?
    ) => {
        impl $ty {
            /// Every value, in the order of its declaration.
            pub const ALL: [$ty; [$($name),+].len()] = [$($ty::$variant),+];
            /// Every value's name, in the order of [`Self::ALL`].
            pub const NAMES: &'static [&'static str] = &[$($name),+];

            /// The name (configuration files, the command line, paths and reports).
            pub const fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),+
                }
            }
        }

        impl ::std::fmt::Display for $ty {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl ::std::str::FromStr for $ty {
            type Err = $crate::UnknownName;
            fn from_str(s: &str) -> ::std::result::Result<Self, $crate::UnknownName> {
                #[allow(unused_mut)]
                let mut hint: ::std::option::Option<&'static str> = None;
                $($(if s == $old { hint = Some($hint); })+)?
                Self::ALL.into_iter().find(|x| x.name() == s).ok_or_else(|| $crate::UnknownName {
                    field: $field,
                    value: s.to_string(),
                    known: Self::NAMES,
                    hint,
                })
            }
        }
    };
}

#[cfg(test)]
mod tests {
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    enum Colour {
        Red,
        DeepBlue,
    }
    crate::named_enum!(Colour, field = "paint.colour", { Red => "red", DeepBlue => "deep-blue" }, moved { "blue" => "`blue` is `deep-blue` now" });

    #[test]
    fn names_round_trip_and_an_unknown_one_names_the_field_the_value_and_the_list() {
        assert_eq!(Colour::ALL, [Colour::Red, Colour::DeepBlue]);
        assert_eq!(Colour::NAMES, ["red", "deep-blue"]);
        for c in Colour::ALL {
            assert_eq!(c.name().parse::<Colour>().unwrap(), c);
            assert_eq!(c.to_string(), c.name());
        }
        let e = "green".parse::<Colour>().unwrap_err();
        assert_eq!(e.to_string(), "`paint.colour` (green) must be one of red, deep-blue");
        let e = "blue".parse::<Colour>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "`paint.colour` (blue) must be one of red, deep-blue; `blue` is `deep-blue` now"
        );
    }
}
