"""The one error type for bad input: it names the file, the table and the key."""


class ConfigError(Exception):
    """A data file (scene, vehicle, pilot, profile, calibration) is malformed.

    The message reads `FILE: [TABLE] KEY: what is wrong`, one line, so the CLI can print it and
    exit 2 without a traceback.
    """

    def __init__(self, file: str, table: str | None, key: str | None, message: str):
        self.file, self.table, self.key, self.message = str(file), table, key, message
        where = str(file)
        if table:
            where += f": [{table}]"
        if key:
            where += f" {key}"
        super().__init__(f"{where}: {message}")
