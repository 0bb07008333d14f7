//! Display units of plot axes: result files hold SI values with their
//! units (the `units` field); a railway engineer reads displacements in
//! millimetres and angles in milliradians, so plots show m as mm and rad
//! as mrad and name the unit on the axis. Quantities without a known unit
//! keep their values and an axis name without brackets.

use crate::field::UniqueMap;

/// How one quantity is shown: a factor from its SI value and the unit.
#[derive(Clone, Debug, PartialEq)]
pub struct DisplayUnit {
    /// Displayed value = factor × SI value.
    pub factor: f64,
    /// The displayed unit (`mm`), if the quantity has one.
    pub unit: Option<String>,
}

impl DisplayUnit {
    /// The display of a quantity whose SI unit is `si` (`None`: unknown).
    pub fn of(si: Option<&str>) -> Self {
        match si {
            Some("m") => Self::scaled(1e3, "mm"),
            Some("rad") => Self::scaled(1e3, "mrad"),
            Some(unit) if !unit.trim().is_empty() => Self::scaled(1.0, unit),
            _ => Self {
                factor: 1.0,
                unit: None,
            },
        }
    }

    /// The display of quantity `name` under a file's `units`.
    pub fn named(units: &UniqueMap<String>, name: &str) -> Self {
        Self::of(units.get(name).map(String::as_str))
    }

    fn scaled(factor: f64, unit: &str) -> Self {
        Self {
            factor,
            unit: Some(unit.to_string()),
        }
    }

    /// An axis label: `text` followed by the unit in brackets.
    pub fn label(&self, text: &str) -> String {
        match &self.unit {
            Some(unit) => format!("{text} [{unit}]"),
            None => text.to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_in_millimetres_angles_in_milliradians_others_unchanged() {
        let units = UniqueMap(vec![
            ("ws.y".to_string(), "m".to_string()),
            ("ws.psi".to_string(), "rad".to_string()),
            ("V".to_string(), "m/s".to_string()),
        ]);
        let y = DisplayUnit::named(&units, "ws.y");
        assert_eq!(
            (y.factor, y.label("max ws.y")),
            (1e3, "max ws.y [mm]".into())
        );
        let psi = DisplayUnit::named(&units, "ws.psi");
        assert_eq!(
            (psi.factor, psi.label("ws.psi")),
            (1e3, "ws.psi [mrad]".into())
        );
        let v = DisplayUnit::named(&units, "V");
        assert_eq!((v.factor, v.label("V")), (1.0, "V [m/s]".into()));
        let x = DisplayUnit::named(&units, "x");
        assert_eq!((x.factor, x.label("x")), (1.0, "x".into()));
    }
}
