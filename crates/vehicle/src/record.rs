//! The outputs of one sample ([`Record`]), their CSV form, and the convention of the
//! horizontal balance-shaft loads ([`HorizontalLoad`]).

use crate::dims::{N_DOF, N_WHEEL};
use crate::model::ContactMask;

/// Which vertical tire load the horizontal balance-shaft loads FCH, FDH (Eq. 32) use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HorizontalLoad {
    /// Whole tire load, static + dynamic: the physical horizontal component (docs/model.md §2.4).
    #[default]
    Total,
    /// Dynamic tire load only, as the paper's Eq. 32 is printed.
    Dynamic,
}

/// Outputs at one sample time. Every value is dynamic, about the static equilibrium; loads
/// are positive in compression.
///
/// The default record is all zeros with every tire in contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Record {
    /// Time from the first sample [s].
    pub t: f64,
    /// Displacements `Z` in the order of `DOF_NAMES` [m, rad].
    pub z: [f64; N_DOF],
    /// Velocities `Z'` [m/s, rad/s].
    pub zd: [f64; N_DOF],
    /// Accelerations `Z''` [m/s^2, rad/s^2].
    pub zdd: [f64; N_DOF],
    /// Frame bearing and beam-end loads FSA, FSB, FSC, FSD, FSE, FSF, FSG, FSH [N].
    pub fs: [f64; 8],
    /// Horizontal balance-shaft loads FCH (left), FDH (right) [N], positive rearwards (+x)
    /// for a positive grounding angle (road rising in the direction of travel).
    pub fh: [f64; 2],
    /// Dynamic tire loads Fd1..Fd6 [N] (`kt (q - z) + ct (q' - z')`).
    pub fd: [f64; N_WHEEL],
    /// Vertical accelerations of the body at A, B (front spring seats), C, D (balance shaft
    /// seats) and of the front axle ends 1, 2 (at the tires) [m/s^2].
    pub acc: [f64; 6],
    /// Tires on the ground at this sample [-]: bit `i` set = wheel `i + 1` in contact
    /// (the bits of [`ContactMask`]). Always `0b11_1111` from the linear [`Simulator`]; from
    /// the [`ContactSimulator`](crate::ContactSimulator) an airborne tire has bit 0 and
    /// `fd = -static` (total load 0).
    pub contact: u8,
}

impl Default for Record {
    fn default() -> Self {
        Record {
            t: 0.0,
            z: [0.0; N_DOF],
            zd: [0.0; N_DOF],
            zdd: [0.0; N_DOF],
            fs: [0.0; 8],
            fh: [0.0; 2],
            fd: [0.0; N_WHEEL],
            acc: [0.0; 6],
            contact: ContactMask::ALL.bits(),
        }
    }
}

/// Number of CSV columns of a [`Record`].
pub const N_CSV_COLUMNS: usize = 34;

/// Number of CSV columns of a [`Record`] with the contact flags ([`Record::CSV_COLUMNS_CONTACT`]).
pub const N_CSV_COLUMNS_CONTACT: usize = N_CSV_COLUMNS + N_WHEEL;

impl Record {
    /// CSV header, the order of [`Record::csv_values`].
    pub const CSV_COLUMNS: [&'static str; N_CSV_COLUMNS] = [
        "t_s",
        "zb_m",
        "pitch_rad",
        "roll_rad",
        "zf_m",
        "roll_f_rad",
        "zm_m",
        "roll_m_rad",
        "zr_m",
        "roll_r_rad",
        "beam_l_rad",
        "beam_r_rad",
        "FSA_N",
        "FSB_N",
        "FSC_N",
        "FSD_N",
        "FCH_N",
        "FDH_N",
        "FSE_N",
        "FSF_N",
        "FSG_N",
        "FSH_N",
        "Fd1_N",
        "Fd2_N",
        "Fd3_N",
        "Fd4_N",
        "Fd5_N",
        "Fd6_N",
        "accA_mps2",
        "accB_mps2",
        "accC_mps2",
        "accD_mps2",
        "acc1_mps2",
        "acc2_mps2",
    ];

    /// The values in the order of [`Record::CSV_COLUMNS`] (SI units).
    #[inline]
    pub fn csv_values(&self) -> [f64; N_CSV_COLUMNS] {
        let mut v = [0.0; N_CSV_COLUMNS];
        self.write_csv_values(&mut v);
        v
    }

    /// Writes the values of [`Record::csv_values`] into the first [`N_CSV_COLUMNS`] slots of
    /// `v` (block copies, no iterator chain: this runs once per sample).
    #[inline(always)]
    fn write_csv_values(&self, v: &mut [f64]) {
        if let Some(v) = v.get_mut(..N_CSV_COLUMNS) {
            v[0] = self.t;
            v[1..12].copy_from_slice(&self.z);
            v[12..16].copy_from_slice(&self.fs[..4]);
            v[16..18].copy_from_slice(&self.fh);
            v[18..22].copy_from_slice(&self.fs[4..]);
            v[22..28].copy_from_slice(&self.fd);
            v[28..34].copy_from_slice(&self.acc);
        }
    }

    /// Appends the values as one comma-separated line (shortest round-trip decimal form,
    /// newline-terminated).
    pub fn write_row(&self, buf: &mut String) {
        write_values(buf, &self.csv_values());
    }

    /// CSV header with the contact flags: [`Record::CSV_COLUMNS`] followed by `contact1` ..
    /// `contact6` (1 = tire on the ground, 0 = airborne), the order of
    /// [`Record::csv_values_contact`].
    pub const CSV_COLUMNS_CONTACT: [&'static str; N_CSV_COLUMNS_CONTACT] = {
        let mut cols = [""; N_CSV_COLUMNS_CONTACT];
        let mut i = 0;
        while i < N_CSV_COLUMNS {
            cols[i] = Record::CSV_COLUMNS[i];
            i += 1;
        }
        let flags = [
            "contact1", "contact2", "contact3", "contact4", "contact5", "contact6",
        ];
        let mut w = 0;
        while w < N_WHEEL {
            cols[N_CSV_COLUMNS + w] = flags[w];
            w += 1;
        }
        cols
    };

    /// Whether wheel `index` (0-based, 0 = wheel 1) is on the ground at this sample.
    pub fn in_contact(&self, index: usize) -> bool {
        ContactMask::from_bits(self.contact).in_contact(index)
    }

    /// The values of [`Record::csv_values`] followed by the contact flags of wheels 1..6
    /// (1.0 in contact, 0.0 airborne), the order of [`Record::CSV_COLUMNS_CONTACT`].
    #[inline]
    pub fn csv_values_contact(&self) -> [f64; N_CSV_COLUMNS_CONTACT] {
        let mut v = [0.0; N_CSV_COLUMNS_CONTACT];
        self.write_csv_values(&mut v);
        for (w, slot) in v.iter_mut().skip(N_CSV_COLUMNS).enumerate() {
            *slot = if (self.contact >> w) & 1 == 1 {
                1.0
            } else {
                0.0
            };
        }
        v
    }

    /// As [`Record::write_row`], with the contact flags ([`Record::csv_values_contact`]).
    pub fn write_row_contact(&self, buf: &mut String) {
        write_values(buf, &self.csv_values_contact());
    }
}

fn write_values(buf: &mut String, values: &[f64]) {
    use std::fmt::Write;
    for (i, v) in values.iter().enumerate() {
        if i > 0 {
            buf.push(',');
        }
        let _ = write!(buf, "{v}");
    }
    buf.push('\n');
}
