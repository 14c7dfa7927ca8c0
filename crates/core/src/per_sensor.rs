//! One value per sensor of the stand: gyro, encoder, centripetal and tangential accelerometer.
//!
//! [`PerSensor<X>`] names its four slots, so a weight, a flag or an error is read as
//! `weights.encoder`, never as `weights[1]` through an index constant; [`map`](PerSensor::map),
//! [`zip`](PerSensor::zip) and the array conversions carry it through the fusion, which works on
//! arrays.

/// A sensor of the stand.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Sensor {
    /// The rate gyro.
    Gyro,
    /// The angle encoder.
    Encoder,
    /// The centripetal accelerometer.
    Centripetal,
    /// The tangential accelerometer (its integrated rate).
    Tangential,
}

impl Sensor {
    /// The four, in the order of [`PerSensor::into_array`].
    pub const ALL: [Sensor; 4] =
        [Sensor::Gyro, Sensor::Encoder, Sensor::Centripetal, Sensor::Tangential];

    /// Its name in tables and messages (`"gyro"`, `"encoder"`, `"centripetal"`, `"tangential"`).
    pub const fn name(self) -> &'static str {
        match self {
            Sensor::Gyro => "gyro",
            Sensor::Encoder => "encoder",
            Sensor::Centripetal => "centripetal",
            Sensor::Tangential => "tangential",
        }
    }
}

/// One `X` per sensor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct PerSensor<X> {
    /// The gyro's.
    pub gyro: X,
    /// The encoder's.
    pub encoder: X,
    /// The centripetal accelerometer's.
    pub centripetal: X,
    /// The tangential accelerometer's.
    pub tangential: X,
}

impl<X> PerSensor<X> {
    /// The same value for every sensor.
    pub fn splat(x: X) -> Self
    where
        X: Clone,
    {
        Self { gyro: x.clone(), encoder: x.clone(), centripetal: x.clone(), tangential: x }
    }

    /// From an array in the order gyro, encoder, centripetal, tangential.
    pub fn from_array([gyro, encoder, centripetal, tangential]: [X; 4]) -> Self {
        Self { gyro, encoder, centripetal, tangential }
    }

    /// As an array in the order gyro, encoder, centripetal, tangential.
    pub fn into_array(self) -> [X; 4] {
        [self.gyro, self.encoder, self.centripetal, self.tangential]
    }

    /// `f` applied to each.
    pub fn map<Y>(self, mut f: impl FnMut(X) -> Y) -> PerSensor<Y> {
        PerSensor {
            gyro: f(self.gyro),
            encoder: f(self.encoder),
            centripetal: f(self.centripetal),
            tangential: f(self.tangential),
        }
    }

    /// Pairs of this and `other`'s values.
    pub fn zip<Y>(self, other: PerSensor<Y>) -> PerSensor<(X, Y)> {
        PerSensor {
            gyro: (self.gyro, other.gyro),
            encoder: (self.encoder, other.encoder),
            centripetal: (self.centripetal, other.centripetal),
            tangential: (self.tangential, other.tangential),
        }
    }

    /// References to each.
    pub fn as_ref(&self) -> PerSensor<&X> {
        PerSensor {
            gyro: &self.gyro,
            encoder: &self.encoder,
            centripetal: &self.centripetal,
            tangential: &self.tangential,
        }
    }

    /// The sensor's value.
    pub fn get(&self, s: Sensor) -> &X {
        match s {
            Sensor::Gyro => &self.gyro,
            Sensor::Encoder => &self.encoder,
            Sensor::Centripetal => &self.centripetal,
            Sensor::Tangential => &self.tangential,
        }
    }

    /// The sensor's value, to change.
    pub fn get_mut(&mut self, s: Sensor) -> &mut X {
        match s {
            Sensor::Gyro => &mut self.gyro,
            Sensor::Encoder => &mut self.encoder,
            Sensor::Centripetal => &mut self.centripetal,
            Sensor::Tangential => &mut self.tangential,
        }
    }

    /// Each sensor with its value, in the order of [`Sensor::ALL`].
    pub fn iter(&self) -> impl Iterator<Item = (Sensor, &X)> {
        Sensor::ALL.into_iter().map(move |s| (s, self.get(s)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_keep_their_names_through_arrays_and_maps() {
        let p = PerSensor::from_array([1, 2, 3, 4]);
        assert_eq!((p.gyro, p.encoder, p.centripetal, p.tangential), (1, 2, 3, 4));
        assert_eq!(p.map(|x| x * 10).into_array(), [10, 20, 30, 40]);
        let z = p.zip(PerSensor::splat('a'));
        assert_eq!(z.centripetal, (3, 'a'));
        let mut q = p;
        *q.get_mut(Sensor::Encoder) = 7;
        assert_eq!(*q.get(Sensor::Encoder), 7);
        let names: [&str; 4] = Sensor::ALL.map(Sensor::name);
        assert_eq!(names, ["gyro", "encoder", "centripetal", "tangential"]);
        assert_eq!(q.iter().map(|(_, &x)| x).sum::<i32>(), 15);
    }
}
