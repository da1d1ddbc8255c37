"""The outputs wing: files, figures and tables only (trajectory files, every matplotlib figure, a sweep's folder,
compare's files, the report's rows and text, the paper's numbers); the commands that make them are app/commands/."""
