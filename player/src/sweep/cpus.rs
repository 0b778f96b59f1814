//! How many plays a sweep runs at once by default: the CPUs this process may use, not the
//! machine's cores, so that the tasks of a job array sharing a node, or a container given two
//! CPUs of sixty-four, do not oversubscribe it.

/// The Slurm variable that says how many CPUs a task was given (`sbatch --cpus-per-task`).
pub const SLURM_CPUS_PER_TASK: &str = "SLURM_CPUS_PER_TASK";

/// The CPUs this process may use: the standard library's count, which on Linux honours the
/// affinity mask (`taskset`, cpusets) and the cgroup CPU quota (v1 and v2, as containers set
/// it), and, inside a Slurm job, no more than `SLURM_CPUS_PER_TASK`. At least 1.
pub fn usable_cpus() -> usize {
    let os = std::thread::available_parallelism().map_or(1, |n| n.get());
    usable(os, std::env::var(SLURM_CPUS_PER_TASK).ok().as_deref())
}

/// [`usable_cpus`] from its inputs: the OS's count and Slurm's variable, if set. A variable
/// that is not a positive whole number is ignored.
pub fn usable(os_cpus: usize, slurm_cpus_per_task: Option<&str>) -> usize {
    let slurm = slurm_cpus_per_task
        .and_then(|s| s.trim().parse::<usize>().ok())
        .filter(|&n| n > 0);
    slurm.map_or(os_cpus, |n| n.min(os_cpus)).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slurm_caps_the_os_count_and_nonsense_is_ignored() {
        assert_eq!(usable(64, None), 64);
        assert_eq!(usable(64, Some("2")), 2);
        assert_eq!(usable(2, Some("8")), 2);
        assert_eq!(usable(8, Some("0")), 8);
        assert_eq!(usable(8, Some("two")), 8);
        assert_eq!(usable(0, None), 1);
    }
}
